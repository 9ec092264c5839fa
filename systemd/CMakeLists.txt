# The head node's unit, for the install tree and (for `systemd-analyze verify` in the tests) the build tree.
set(HRR_DOC_DIR ${CMAKE_INSTALL_FULL_DOCDIR})
set(HRR_BIN_DIR ${CMAKE_INSTALL_FULL_BINDIR})
configure_file(hrr-gateway.service.in ${CMAKE_CURRENT_BINARY_DIR}/install/hrr-gateway.service @ONLY)
set(HRR_BIN_DIR ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
configure_file(hrr-gateway.service.in ${CMAKE_CURRENT_BINARY_DIR}/build-tree/hrr-gateway.service @ONLY)

# systemd looks in <prefix>/lib/systemd/system for /usr and /usr/local alike.
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/install/hrr-gateway.service DESTINATION lib/systemd/system)
install(FILES hrr.sysusers.conf DESTINATION lib/sysusers.d RENAME hrr.conf)
