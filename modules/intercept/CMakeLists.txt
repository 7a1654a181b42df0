# Pure interception laws + controller (no LCM) and the thin process.
add_library(ms_intercept intercept_law.cpp intercept_controller.cpp)
target_include_directories(ms_intercept PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ms_intercept PUBLIC ms::common ms::avoidance Eigen3::Eigen)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(ms-intercept main.cpp)
  target_link_libraries(ms-intercept PRIVATE ms_intercept)
endif()
