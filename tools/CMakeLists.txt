add_executable(hrr-probe probe/probe_main.cpp probe/probe_client.cpp probe/test_pattern.cpp)
target_link_libraries(hrr-probe PRIVATE hrr_link hrr_codec hrr_gateway_logic hrr_warnings)

# hrr-link-relay: a shaped link between two sites on one machine (delay, rate, bounded buffer, cuts).
add_library(hrr_relay relay/link_shaping.cpp relay/link_relay.cpp)
target_link_libraries(hrr_relay PUBLIC hrr_common Boost::headers spdlog::spdlog Threads::Threads PRIVATE hrr_warnings)
add_executable(hrr-link-relay relay/main.cpp)
target_link_libraries(hrr-link-relay PRIVATE hrr_relay hrr_warnings)
