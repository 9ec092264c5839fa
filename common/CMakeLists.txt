add_library(hrr_common
  math/mat4.cpp
  concurrency/thread_pool.cpp
  math/camera.cpp
  math/cube_faces.cpp
  math/off_axis.cpp
  image/png_writer.cpp
  net/host_port.cpp
  net/tcp_wire_bytes.cpp
  memory/huge_pages.cpp
)
target_include_directories(hrr_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_common PRIVATE hrr_warnings)
target_link_libraries(hrr_common PUBLIC Threads::Threads)
find_package(PNG REQUIRED)
target_link_libraries(hrr_common PUBLIC PNG::PNG)

# Triangle meshes from OBJ and STL files (gzipped or not): the remote's scene, the nodes' local content.
find_package(ZLIB REQUIRED)
add_library(hrr_mesh mesh/mesh_loader.cpp)
target_include_directories(hrr_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_mesh PUBLIC ZLIB::ZLIB PRIVATE hrr_warnings)

# The cluster config (../shared/CONFIG.md §3): every process of the display cluster reads it.
add_library(hrr_config
  config/config_loader.cpp
  config/json_reader.cpp
  config/json_depth.cpp
)
target_link_libraries(hrr_config PUBLIC hrr_common nlohmann_json::nlohmann_json PRIVATE hrr_warnings)

# The display cluster's MPI plumbing: communicators, polite waiting.
if(MPI_CXX_FOUND)
  add_library(hrr_cluster_mpi mpi/cluster_comms.cpp)
  target_link_libraries(hrr_cluster_mpi PUBLIC hrr_common MPI::MPI_CXX PRIVATE hrr_warnings)
endif()
