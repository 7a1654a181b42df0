ms_add_gtest(test_netns test_netns.cpp LABELS integration)
add_dependencies(test_netns ms-scenario ms-logger ms-launch ms-sim ms-arbiter ms-posture
                 ms-intercept ms-ball-estimator ms-range-fusion)
