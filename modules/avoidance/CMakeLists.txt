# Tangent obstacle avoidance (seed 000 Section V, eqs. 22-26): a pure library, no process.
# Used by ms-posture and by the ball-interception controller (ball as an obstacle).
add_library(ms_avoidance src/avoidance.cpp)
target_include_directories(ms_avoidance PUBLIC include)
target_link_libraries(ms_avoidance PUBLIC ms::common)
add_library(ms::avoidance ALIAS ms_avoidance)
