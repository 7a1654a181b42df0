# ms_o2a: occlusion + obstacle avoidance law (seed 002 eqs. 8-13), pure.
add_library(ms_o2a o2a_law.cpp)
target_include_directories(ms_o2a PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ms_o2a PUBLIC ms_cart)
add_executable(ms-o2a main.cpp)
target_link_libraries(ms-o2a PRIVATE ms_o2a ms::common)
