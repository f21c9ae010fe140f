nlos_module(nlos_dataset nlos_render nlos_scenes nlos_core)
# MPI's communicator is the plugin nlos-mpi.so (plugins/mpi_comm.cpp), opened when a run asks for
# MPI (dataset/comm.cpp), so that no other run loads Open MPI. Beside the nlos executable; found at
# its built path, beside the executable, or at NLOS_MPI_PLUGIN (core/plugin.h).
if(NLOS_MPI)
  nlos_plugin(nlos-mpi plugins/mpi_comm.cpp nlos_dataset NLOS_MPI_PLUGIN_PATH MPI::MPI_C)
  target_compile_definitions(nlos_dataset PUBLIC NLOS_HAVE_MPI=1)
endif()
