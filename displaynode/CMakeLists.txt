# The display-node agent's parts. So far: its end of the cluster's MPI link.
if(TARGET hrr_cluster_mpi)
  add_library(hrr_displaynode_mpi receiver.cpp)
  target_link_libraries(hrr_displaynode_mpi PUBLIC hrr_cluster_mpi hrr_protocol PRIVATE hrr_warnings)
endif()
