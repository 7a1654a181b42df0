# Diffdrive (seed 001) tests: pure-law unit tests, fusion filter unit tests, process-level
# integration tests (lock-step over loopback LCM) and the scenarios.
ms_add_gtest(test_diffdrive_unit test_nav_law.cpp test_ranges3_filter.cpp
             LIBS ms_adaptive_nav ms_range_fusion LABELS unit)
