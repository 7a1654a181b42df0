ms_add_gtest(test_launch test_launch.cpp LIBS ms_launch LABELS integration)
add_dependencies(test_launch ms-launch)
ms_add_gtest(test_metrics test_metrics.cpp LIBS ms_scenario_lib LABELS unit)

add_executable(ms-test-fakesim fake_sim.cpp)
target_link_libraries(ms-test-fakesim PRIVATE ms_scenario_lib)
ms_add_gtest(test_scenario_runner test_scenario_runner.cpp LIBS ms_scenario_lib LABELS integration)
add_dependencies(test_scenario_runner ms-scenario ms-logger ms-launch ms-test-fakesim ms-test-echo)
