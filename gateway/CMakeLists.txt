# The gateway's parts with no I/O: views from the pose, tracking parsers, the
# frame assembler and the router. The daemon (link, MPI fan-out, status) builds on them.
add_library(hrr_gateway_logic
  frame_assembler.cpp
  node_queue.cpp
  tile_continuity.cpp
  request_policy.cpp
  in_flight_target.cpp
  codec_policy.cpp
  codec_settings.cpp
  gateway_stats.cpp
  request_loop.cpp
  motion_to_photon.cpp
  menu_items.cpp
  wand_menu.cpp
  refresh_policy.cpp
  remote_parameters.cpp
  running_settings.cpp
  router.cpp
  scene_lights.cpp
  wand_outputs.cpp
  tracking/dtrack_parser.cpp
  tracking/json_pose_parser.cpp
  tracking/pose_check.cpp
  tracking/pose_tracker.cpp
)
target_link_libraries(hrr_gateway_logic PUBLIC hrr_views hrr_config hrr_protocol PRIVATE spdlog::spdlog hrr_warnings)

# The status page goes into the binary (a head node may have no internet, and no files beside it).
file(READ status/status_page.html STATUS_PAGE_HTML)
configure_file(status/status_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/status_page.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS status/status_page.html)

# The link to the remote and the frame path from it (no MPI: the sink is an interface).
add_library(hrr_gateway_daemon
  auto_codecs.cpp
  frame_path.cpp
  gateway_core.cpp
  remote_link.cpp
  service_notifier.cpp
  settings_control.cpp
  settings_reloader.cpp
  tracking/tracking_port.cpp
  status/access_token.cpp
  status/http_request.cpp
  status/metrics_text.cpp
  status/status_json.cpp
  status/status_routes.cpp
  status/status_server.cpp
  status/wrong_token_limiter.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/status_page.cpp
)
target_link_libraries(hrr_gateway_daemon PUBLIC hrr_gateway_logic hrr_link hrr_codec nlohmann_json::nlohmann_json OpenSSL::Crypto PRIVATE hrr_warnings)
# systemd's notify protocol (Type=notify), when libsystemd-dev is there.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(LIBSYSTEMD QUIET IMPORTED_TARGET libsystemd)
endif()
if(LIBSYSTEMD_FOUND)
  target_link_libraries(hrr_gateway_daemon PRIVATE PkgConfig::LIBSYSTEMD)
  target_compile_definitions(hrr_gateway_daemon PRIVATE HRR_HAVE_SYSTEMD=1)
endif()

# Fan-out over MPI (rank 0 of the display cluster's job).
if(TARGET hrr_cluster_mpi)
  add_library(hrr_gateway_mpi mpi_fanout.cpp)
  target_link_libraries(hrr_gateway_mpi PUBLIC hrr_gateway_logic hrr_cluster_mpi spdlog::spdlog PRIVATE hrr_warnings)
endif()

add_executable(hrr-gateway main.cpp)
target_link_libraries(hrr-gateway PRIVATE hrr_gateway_daemon hrr_warnings)
if(TARGET hrr_gateway_mpi)
  target_link_libraries(hrr-gateway PRIVATE hrr_gateway_mpi)
  target_compile_definitions(hrr-gateway PRIVATE HRR_HAVE_MPI=1)
endif()

# hrr-launch: the MPI job from the config, signals relayed to rank 0 (CONFIG.md §1).
add_library(hrr_launch launch/mpirun_command.cpp launch/process_tree.cpp launch/signal_relay.cpp)
target_link_libraries(hrr_launch PUBLIC hrr_config PRIVATE hrr_warnings)
add_executable(hrr-launch launch/main.cpp)
target_link_libraries(hrr-launch PRIVATE hrr_launch hrr_warnings)
