add_executable(ms-sim-responder responder.cpp)
target_link_libraries(ms-sim-responder PRIVATE ms::common)
