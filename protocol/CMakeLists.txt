# The message layer (no I/O): what the fuzzer and most tests link.
add_library(hrr_protocol
  error.cpp
  messages.cpp
  message_validation.cpp
  message_codec.cpp
  stream_decoder.cpp
  session_state.cpp
)
target_include_directories(hrr_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_protocol PUBLIC hrr_common PRIVATE hrr_warnings)

# The transport: Asio sessions over TCP and TLS.
add_library(hrr_link
  endpoint.cpp
  session.cpp
  tls.cpp
)
target_link_libraries(hrr_link PUBLIC hrr_protocol Boost::headers OpenSSL::SSL OpenSSL::Crypto spdlog::spdlog Threads::Threads
                               PRIVATE hrr_warnings)
target_compile_definitions(hrr_link PUBLIC BOOST_ASIO_NO_DEPRECATED)
