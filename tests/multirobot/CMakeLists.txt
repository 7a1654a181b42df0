# Issue 15.3: many robots, each its own stack, in one lock-step run (omni_team_10).
if(TARGET ms-sim AND TARGET ms-scenario)
  ms_add_gtest(test_omni_team test_omni_team.cpp LABELS scenario)
  foreach(t ms-scenario ms-sim ms-launch ms-logger ms-arbiter ms-range-fusion ms-posture)
    add_dependencies(test_omni_team ${t})
  endforeach()
endif()
