# Python scripts of tools/ against the lcm-gen --python types of this build.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)  # the types: target ms_lcmtypes_python (ALL)
  add_test(NAME BenchPy.DecodesLogsWithTheGeneratedTypes
           COMMAND ${Python3_EXECUTABLE} -B ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_decode.py -v)
  set_tests_properties(BenchPy.DecodesLogsWithTheGeneratedTypes PROPERTIES
                       LABELS unit
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lcmtypes/python")
endif()
if(Python3_Interpreter_FOUND)  # runs ms-lcm-ping and bench_cold_calls of this build
  add_test(NAME BenchPy.RelayChainAndColdCallsRun
           COMMAND ${Python3_EXECUTABLE} -B ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_sections.py -v)
  set_tests_properties(BenchPy.RelayChainAndColdCallsRun PROPERTIES
                       LABELS integration
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lcmtypes/python;MS_BUILD_DIR=${CMAKE_BINARY_DIR}")
endif()
