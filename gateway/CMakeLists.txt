# The gateway's parts with no I/O: views from the pose, tracking parsers, the
# frame assembler and the router. The daemon (link, MPI fan-out, status) builds on them.
add_library(hrr_gateway_core
  frame_assembler.cpp
  head_pose.cpp
  node_queue.cpp
  request_policy.cpp
  router.cpp
  view_planner.cpp
  tracking/dtrack_parser.cpp
  tracking/json_pose_parser.cpp
  tracking/pose_check.cpp
  tracking/pose_tracker.cpp
)
target_link_libraries(hrr_gateway_core PUBLIC hrr_config hrr_protocol PRIVATE hrr_warnings)

# The link to the remote and the frame path from it (no MPI: the sink is an interface).
add_library(hrr_gateway_link
  gateway_core.cpp
  remote_link.cpp
  status/status_json.cpp
  status/status_server.cpp
)
target_link_libraries(hrr_gateway_link PUBLIC hrr_gateway_core hrr_link hrr_codec nlohmann_json::nlohmann_json PRIVATE hrr_warnings)

# Fan-out over MPI (rank 0 of the display cluster's job).
if(TARGET hrr_cluster_mpi)
  add_library(hrr_gateway_mpi mpi_fanout.cpp)
  target_link_libraries(hrr_gateway_mpi PUBLIC hrr_gateway_core hrr_cluster_mpi PRIVATE hrr_warnings)
endif()

add_executable(hrr-gateway main.cpp)
target_link_libraries(hrr-gateway PRIVATE hrr_gateway_link hrr_warnings)
if(TARGET hrr_gateway_mpi)
  target_link_libraries(hrr-gateway PRIVATE hrr_gateway_mpi)
  target_compile_definitions(hrr-gateway PRIVATE HRR_HAVE_MPI=1)
endif()
