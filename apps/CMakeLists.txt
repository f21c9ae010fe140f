# Every apps/cmd_*.cpp defines one subcommand of `nlos`, an entry of the table in main.cpp (apps/command.h).
file(GLOB NLOS_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(nlos ${NLOS_APP_SOURCES})
target_link_libraries(nlos PRIVATE nlos_core nlos_render nlos_recon nlos_analysis nlos_scenes nlos_dataset CLI11::CLI11)
# HDF5 and matio from their static archives: no libcurl chain at start-up (core/CMakeLists.txt).
set_target_properties(nlos PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} NLOS_STATIC_HDF5 ON)
