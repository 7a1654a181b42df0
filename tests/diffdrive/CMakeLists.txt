# Diffdrive (seed 001) tests: pure-law unit tests, fusion filter unit tests, process-level
# integration tests (lock-step over loopback LCM) and the scenarios.
ms_add_gtest(test_diffdrive_unit test_nav_law.cpp test_ranges3_filter.cpp test_plant_sweeps.cpp
             LIBS ms_adaptive_nav ms_range_fusion LABELS unit)

set(MS_DD_STACK ms-sim ms-range-fusion ms-adaptive-nav ms-arbiter)
ms_add_gtest(test_diffdrive_scenarios test_diffdrive_scenarios.cpp
             LIBS ms_adaptive_nav LABELS scenario)
add_dependencies(test_diffdrive_scenarios ${MS_DD_STACK})

ms_add_gtest(test_diffdrive_processes test_diffdrive_processes.cpp LABELS integration)
add_dependencies(test_diffdrive_processes ms-adaptive-nav ms-range-fusion)

if(MS_BUILD_BENCHMARKS)
  add_executable(ms-bench-diffdrive bench_diffdrive.cpp)
  target_link_libraries(ms-bench-diffdrive PRIVATE ms_adaptive_nav ms_range_fusion
                        ms_test_harness benchmark::benchmark)
  add_dependencies(ms-bench-diffdrive ${MS_DD_STACK})
endif()

# Through the scenario runner.
ms_add_gtest(test_diffdrive_runner test_diffdrive_runner.cpp LABELS scenario)
add_dependencies(test_diffdrive_runner ${MS_DD_STACK} ms-scenario ms-launch ms-logger)

ms_add_gtest(test_diffdrive_plot test_diffdrive_plot.cpp LIBS opencv_imgcodecs LABELS integration)
add_dependencies(test_diffdrive_plot ms-diffdrive-plot)
if(TARGET ms_campaign_lib)
  ms_add_gtest(test_diffdrive_campaign_loop test_diffdrive_campaign_loop.cpp
               LIBS ms_adaptive_nav ms_range_fusion ms_campaign_lib LABELS unit)
endif()
