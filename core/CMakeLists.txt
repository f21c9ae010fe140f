file(GLOB NLOS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nlos_core STATIC ${NLOS_CORE_SOURCES})
target_include_directories(nlos_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(nlos_core PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(nlos_core
  PUBLIC nlohmann_json::nlohmann_json TBB::tbb PkgConfig::FFTW3F ${FFTW3F_THREADS_LIB} Threads::Threads
  PRIVATE ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES} PkgConfig::OIIO PkgConfig::MATIO)
# zlib: MATLAB level-5 captures are checked stream by stream before matio reads them (capture_io.cpp).
find_package(ZLIB REQUIRED)
target_link_libraries(nlos_core PRIVATE ZLIB::ZLIB)

# nlos-h5probe: the process that opens each HDF5 file before the library reads it (hdf5_probe_process.cpp),
# beside the nlos executable. Only the walk and libhdf5: its start is a few milliseconds.
add_executable(nlos-h5probe h5probe/main.cpp hdf5_probe.cpp)
target_include_directories(nlos-h5probe PRIVATE ${PROJECT_SOURCE_DIR} ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
# With libhdf5's static archive where it is installed (Debian's libhdf5-dev has it): the shared
# library pulls in 37 others (libcurl and its TLS stack, for a driver the probe never uses), and the
# helper took 38 ms to start and answer instead of 23 (python/bench/hdf5_probe.py).
set(nlos_h5probe_hdf5 ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES})
if(HDF5_C_LIBRARY_hdf5 MATCHES "\\.so$" AND HDF5_C_LIBRARY_sz AND HDF5_C_LIBRARY_z)
  string(REGEX REPLACE "\\.so$" ".a" nlos_hdf5_archive "${HDF5_C_LIBRARY_hdf5}")
  if(EXISTS "${nlos_hdf5_archive}")
    set(nlos_h5probe_hdf5 "${nlos_hdf5_archive}" "${HDF5_C_LIBRARY_sz}" "${HDF5_C_LIBRARY_z}" m ${CMAKE_DL_LIBS})
  endif()
endif()
target_link_libraries(nlos-h5probe PRIVATE ${nlos_h5probe_hdf5})
set_target_properties(nlos-h5probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# The library finds it at its built path (and otherwise beside the executable, or at NLOS_H5PROBE).
add_dependencies(nlos_core nlos-h5probe)
target_compile_definitions(nlos_core PRIVATE NLOS_H5PROBE_PATH="$<TARGET_FILE:nlos-h5probe>")
