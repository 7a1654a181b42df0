add_executable(ms-sim-responder responder.cpp)
target_link_libraries(ms-sim-responder PRIVATE ms::common)

ms_add_gtest(test_sim_world test_sim_world.cpp LIBS ms::sim LABELS unit)
ms_add_gtest(test_sim_lockstep test_sim_lockstep.cpp LIBS ms::sim LABELS integration)
add_dependencies(test_sim_lockstep ms-sim ms-sim-responder)
