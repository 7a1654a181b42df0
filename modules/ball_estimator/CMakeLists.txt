# Pure filter library (no LCM) + thin process.
add_library(ms_ball_estimator ball_filter.cpp)
target_include_directories(ms_ball_estimator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ms_ball_estimator PUBLIC Eigen3::Eigen)
add_executable(ms-ball-estimator main.cpp)
target_link_libraries(ms-ball-estimator PRIVATE ms_ball_estimator ms::common)
