add_executable(ms-logger logger.cpp)
target_link_libraries(ms-logger PRIVATE ms::common)
