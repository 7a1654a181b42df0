ms_add_gtest(test_cart_laws test_cart_laws.cpp LIBS ms_o2a ms_cart LABELS unit)
