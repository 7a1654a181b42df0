add_executable(ms-lcm-ping lcm_ping.cpp)
target_link_libraries(ms-lcm-ping PRIVATE ms::common)
