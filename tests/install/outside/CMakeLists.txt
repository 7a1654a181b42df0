# A project outside motionstack: uses the installed message types and the common library.
cmake_minimum_required(VERSION 3.25)
project(outside LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(motionstack 0.1 REQUIRED)
add_executable(outside main.cpp)
target_link_libraries(outside PRIVATE motionstack::common motionstack::lcmtypes
                      motionstack::ball_estimator)
# For the install test: where the package says its Java types and data files are.
file(WRITE ${CMAKE_BINARY_DIR}/paths.txt
     "jar=${motionstack_JAR}\nshare=${motionstack_SHARE_DIR}\n")
