# Omni motion + obstacle avoidance (issue 5, items 2-4).
ms_add_gtest(test_omni_avoidance test_avoidance.cpp LIBS ms_avoidance LABELS unit)
ms_add_gtest(test_omni_posture test_posture.cpp LIBS ms_posture LABELS unit)
ms_add_gtest(test_omni_fusion test_omni_fusion.cpp LIBS ms_range_fusion LABELS unit)
ms_add_gtest(test_omni_posture_process test_posture_process.cpp LABELS integration)
add_dependencies(test_omni_posture_process ms-posture)

# Benchmark (not a test): per-tick compute of avoidance, posture, omni fusion.
if(MS_BUILD_BENCHMARKS)
  add_executable(bench_omni_nav bench_omni_nav.cpp)
  target_link_libraries(bench_omni_nav PRIVATE ms_posture ms_range_fusion benchmark::benchmark)
endif()

# Scenarios through real processes (ms-sim + omni stack) in lock-step.
ms_add_gtest(test_omni_scenarios test_omni_scenarios.cpp LIBS ms_posture LABELS scenario)
add_dependencies(test_omni_scenarios ms-posture ms-range-fusion ms-arbiter)
add_dependencies(test_omni_scenarios ms-sim ms-scenario ms-launch ms-logger ms-dribble)
ms_add_gtest(test_omni_fusion_process test_omni_fusion_process.cpp LABELS integration)
add_dependencies(test_omni_fusion_process ms-range-fusion)

# The campaign's `moving` worlds on the pure libraries (tracker + posture + motor model).
ms_add_gtest(test_omni_moving_loop test_omni_moving_loop.cpp
             LIBS ms_posture ms_range_fusion ms_campaign_lib LABELS unit)
