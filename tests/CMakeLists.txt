include(GoogleTest)

# Test support: child-process harness over an isolated LCM URL, and small helper
# executables used by integration tests.
add_library(ms_test_harness support/harness.cpp)
target_include_directories(ms_test_harness PUBLIC support)
target_link_libraries(ms_test_harness PUBLIC ms::common GTest::gtest)
target_compile_definitions(ms_test_harness PUBLIC
  MS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  MS_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/test-bin"
  MS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# ms_test_helper(TARGET): a test helper executable (ms-test-*) goes to build/test-bin, not
# beside the user tools in build/bin, and is never installed. The harness finds it there
# (bin("ms-test-x")) and puts test-bin on the tests' PATH (ms-launch / ms-replay children).
function(ms_test_helper target)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                             ${CMAKE_BINARY_DIR}/test-bin)
endfunction()

add_executable(ms-test-echo support/echo.cpp)
target_link_libraries(ms-test-echo PRIVATE ms::common)
ms_test_helper(ms-test-echo)

# ms_add_gtest(NAME SOURCES... [LIBS libs...]) - one gtest executable, each test case run
# as its own ctest test (own process, hence own isolated LCM port).
function(ms_add_gtest name)
  cmake_parse_arguments(A "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${A_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ms_test_harness GTest::gtest_main ${A_LIBS})
  ms_test_helper(${name})  # build/test-bin: build/bin holds the user tools only
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS "${A_LABELS}")
endfunction()

ms_add_gtest(test_common unit/test_common.cpp unit/test_tick_sync.cpp unit/test_params_cli.cpp
             unit/test_param_schema.cpp unit/test_port_alloc.cpp unit/test_bus.cpp
             LABELS unit)
ms_add_gtest(test_messages unit/test_messages.cpp LABELS unit)
# Its own executable: it replaces operator new to count the message path's allocations.
ms_add_gtest(test_msg_path unit/test_msg_path.cpp LABELS unit)
ms_add_gtest(test_rt_priority unit/test_rt_priority.cpp LABELS unit)
ms_add_gtest(test_transport integration/test_transport.cpp LABELS integration)
add_dependencies(test_transport ms-lcm-ping ms-test-echo)

# Further test folders (one per area: sim, tools, omni, diffdrive, cart) add themselves.
file(GLOB MS_TEST_DIRS CONFIGURE_DEPENDS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT MS_TEST_DIRS)
foreach(dir ${MS_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
