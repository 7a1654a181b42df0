add_executable(ms-bus-url main.cpp)
target_link_libraries(ms-bus-url PRIVATE ms::common)
