# bench_cold_calls: one call after a control period of sleep against back to back (section 1
# of tools/bench/run). OpenSSL comes with ms::common (ms/auth).
add_executable(bench_cold_calls cold_calls.cpp)
target_link_libraries(bench_cold_calls PRIVATE ms::common)
