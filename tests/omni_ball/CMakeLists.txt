# Ball estimator and interception: unit tests of the laws, process-level bad-input tests,
# and the omni_intercept scenarios driven through the real processes.
ms_add_gtest(test_omni_ball_unit
  test_ball_filter.cpp test_intercept_law.cpp test_intercept_closed_loop.cpp
  LIBS ms_ball_estimator ms_intercept LABELS unit)
ms_add_gtest(test_omni_ball_nodes test_omni_ball_nodes.cpp LABELS integration)
add_dependencies(test_omni_ball_nodes ms-ball-estimator ms-intercept ms-arbiter)
