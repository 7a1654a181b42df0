# bench_sim: physics cost vs obstacles, per-model tick cost, lock-step real-time factor.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE ms_sim)
target_compile_definitions(bench_sim PRIVATE MS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                             MS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(bench_sim ms-sim ms-sim-responder)
