ms_add_gtest(test_cart_laws test_cart_laws.cpp LIBS ms_o2a ms_cart LABELS unit)
ms_add_gtest(test_sonar_fusion test_sonar_fusion.cpp LIBS ms_range_fusion LABELS unit)
ms_add_gtest(test_sonar_fusion_equivalence test_sonar_fusion_equivalence.cpp
             sonar_fusion_reference.cpp LIBS ms_range_fusion LABELS unit)
ms_add_gtest(test_vision test_vision.cpp LIBS ms_vision ms_render LABELS unit)
ms_add_gtest(test_cart_closed_loop test_cart_closed_loop.cpp
             LIBS ms_vision ms_o2a ms_cart ms_range_fusion ms_render LABELS unit)
ms_add_gtest(test_cart_processes test_cart_processes.cpp
             LIBS ms_range_fusion ms_cart ms_render opencv_imgproc LABELS integration)
add_dependencies(test_cart_processes ms-vision ms-range-fusion ms-visual-servo ms-o2a)
ms_add_gtest(test_cart_scenarios test_cart_scenarios.cpp LABELS scenario)
add_dependencies(test_cart_scenarios ms-scenario ms-sim ms-launch ms-logger ms-arbiter
                 ms-vision ms-range-fusion ms-visual-servo ms-o2a)
if(MS_BUILD_BENCHMARKS)
  add_executable(bench_cart bench_cart.cpp sonar_fusion_reference.cpp)
  target_link_libraries(bench_cart PRIVATE ms_vision ms_o2a ms_cart ms_range_fusion ms_render
                        benchmark::benchmark)
endif()
ms_add_gtest(test_cart_sim_kinematics test_cart_sim_kinematics.cpp LIBS ms_cart ms_sim
             LABELS unit)
if(TARGET ms_campaign_lib)
  ms_add_gtest(test_cart_campaign_loop test_cart_campaign_loop.cpp
               LIBS ms_vision ms_o2a ms_cart ms_range_fusion ms_render ms_campaign_lib
               LABELS unit)
endif()
