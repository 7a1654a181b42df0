ms_add_gtest(test_launch test_launch.cpp LIBS ms_launch LABELS integration)
add_dependencies(test_launch ms-launch)
ms_add_gtest(test_metrics test_metrics.cpp LIBS ms_scenario_lib LABELS unit)
