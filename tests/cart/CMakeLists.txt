ms_add_gtest(test_cart_laws test_cart_laws.cpp LIBS ms_o2a ms_cart LABELS unit)
ms_add_gtest(test_sonar_fusion test_sonar_fusion.cpp LIBS ms_range_fusion LABELS unit)
