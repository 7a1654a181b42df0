# Omni motion + obstacle avoidance (issue 5, items 2-4).
ms_add_gtest(test_omni_avoidance test_avoidance.cpp LIBS ms_avoidance LABELS unit)
ms_add_gtest(test_omni_posture test_posture.cpp LIBS ms_posture LABELS unit)
ms_add_gtest(test_omni_fusion test_omni_fusion.cpp LIBS ms_range_fusion LABELS unit)
