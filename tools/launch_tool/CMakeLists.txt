# ms-launch: the process script. Library ms_launch (launch files, child processes) is
# shared with ms-scenario and ms-replay.
add_library(ms_launch launch_file.cpp child.cpp launcher.cpp)
target_include_directories(ms_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ms_launch PUBLIC ms::common)
target_compile_definitions(ms_launch PRIVATE MS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(ms-launch main.cpp)
target_link_libraries(ms-launch PRIVATE ms_launch)
