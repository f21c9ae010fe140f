nlos_module(nlos_dataset nlos_render nlos_scenes nlos_core)
# MPI's communicator is the plugin nlos-mpi.so (plugins/mpi_comm.cpp), opened when a run asks for
# MPI (dataset/comm.cpp), so that no other run loads Open MPI. Beside the nlos executable; found at
# its built path, beside the executable, or at NLOS_MPI_PLUGIN (core/plugin.h).
if(NLOS_MPI)
  add_library(nlos-mpi MODULE plugins/mpi_comm.cpp)
  target_include_directories(nlos-mpi PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(nlos-mpi PRIVATE MPI::MPI_C)
  set_target_properties(nlos-mpi PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                                            CXX_VISIBILITY_PRESET hidden)
  add_dependencies(nlos_dataset nlos-mpi)
  target_compile_definitions(nlos_dataset PUBLIC NLOS_HAVE_MPI=1)
  target_compile_definitions(nlos_dataset PRIVATE NLOS_MPI_PLUGIN_PATH="$<TARGET_FILE:nlos-mpi>")
endif()
