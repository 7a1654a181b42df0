# Viewer and terminal tools (issue 16): ms-log, ms-topic, ms-view.
find_package(nlohmann_json 3 REQUIRED)
ms_add_gtest(test_terminal_tools test_terminal_tools.cpp LIBS nlohmann_json::nlohmann_json
             LABELS integration)
add_dependencies(test_terminal_tools ms-log ms-topic)
if(TARGET ms-sim AND TARGET ms-arbiter)
  add_dependencies(test_terminal_tools ms-sim ms-arbiter ms-scenario ms-logger ms-launch)
endif()

find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
ms_add_gtest(test_view test_view.cpp LIBS nlohmann_json::nlohmann_json PkgConfig::HTTPLIB
             opencv_core opencv_imgcodecs LABELS integration browser)
add_dependencies(test_view ms-view ms-launch)
if(TARGET ms-sim AND TARGET ms-arbiter)
  add_dependencies(test_view ms-sim ms-arbiter ms-scenario ms-logger)
endif()
if(TARGET ms-range-fusion AND TARGET ms-adaptive-nav)
  add_dependencies(test_view ms-range-fusion ms-adaptive-nav)
endif()

ms_add_gtest(test_replay_recipe test_replay_recipe.cpp LABELS integration)
add_dependencies(test_replay_recipe ms-logger ms-launch)
if(TARGET ms-sim AND TARGET ms-range-fusion AND TARGET ms-adaptive-nav)
  add_dependencies(test_replay_recipe ms-sim ms-arbiter ms-range-fusion ms-adaptive-nav)
endif()

ms_add_gtest(test_cli_conventions test_cli_conventions.cpp LABELS integration)
add_dependencies(test_cli_conventions ms-logger ms-launch ms-log ms-topic ms-view ms-test-echo
                 ms-test-fakesim ms-test-lowpass)
