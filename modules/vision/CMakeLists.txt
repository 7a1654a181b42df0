# ms_vision: dot and occluder extraction (OpenCV, pure); ms-vision: the process.
add_library(ms_vision vision.cpp)
target_include_directories(ms_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ms_vision PUBLIC ms_cart opencv_core opencv_imgproc opencv_calib3d)
add_executable(ms-vision main.cpp)
target_link_libraries(ms-vision PRIVATE ms_vision ms::common)
