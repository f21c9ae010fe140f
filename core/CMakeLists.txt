# HDF5 and matio, as nlos_core links them: the shared libraries, except in a target whose property
# NLOS_STATIC_HDF5 is ON (the nlos executable, apps/CMakeLists.txt), which takes their static archives
# where they are installed (Debian's libhdf5-dev and libmatio-dev have them). The shared libhdf5
# pulls in 37 others (libcurl and its TLS stack, for a driver the project never uses): loading them
# took 20-25 ms of every start of nlos (benchmarks/README.md, "Start-up"). The Python module keeps
# the shared ones (the archives are not position-independent).
set(nlos_hdf5_shared ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES})
set(nlos_hdf5_static ${nlos_hdf5_shared})
set(nlos_matio_static PkgConfig::MATIO ${nlos_hdf5_shared})
if(HDF5_C_LIBRARY_hdf5 MATCHES "\\.so$" AND HDF5_C_LIBRARY_sz AND HDF5_C_LIBRARY_z)
  string(REGEX REPLACE "\\.so$" ".a" nlos_hdf5_archive "${HDF5_C_LIBRARY_hdf5}")
  string(REGEX REPLACE "\\.so$" ".a" nlos_matio_archive "${pkgcfg_lib_MATIO_matio}")
  if(EXISTS "${nlos_hdf5_archive}")
    set(nlos_hdf5_static "${nlos_hdf5_archive}" "${HDF5_C_LIBRARY_sz}" "${HDF5_C_LIBRARY_z}" m ${CMAKE_DL_LIBS})
    if(EXISTS "${nlos_matio_archive}")
      set(nlos_matio_static "${nlos_matio_archive}" ${nlos_hdf5_static})
    endif()
  endif()
endif()
add_library(nlos_hdf5_matio INTERFACE)
target_include_directories(nlos_hdf5_matio INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(nlos_hdf5_matio INTERFACE
  "$<IF:$<BOOL:$<TARGET_PROPERTY:NLOS_STATIC_HDF5>>,${nlos_matio_static},PkgConfig::MATIO;${nlos_hdf5_shared}>")

file(GLOB NLOS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nlos_core STATIC ${NLOS_CORE_SOURCES})
target_include_directories(nlos_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(nlos_core PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(nlos_core
  PUBLIC nlohmann_json::nlohmann_json TBB::tbb PkgConfig::FFTW3F ${FFTW3F_THREADS_LIB} Threads::Threads
  PRIVATE nlos_hdf5_matio ${CMAKE_DL_LIBS})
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
target_link_libraries(nlos-h5probe PRIVATE ${nlos_hdf5_static})
set_target_properties(nlos-h5probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# The library finds it at its built path (and otherwise beside the executable, or at NLOS_H5PROBE).
add_dependencies(nlos_core nlos-h5probe)
target_compile_definitions(nlos_core PRIVATE NLOS_H5PROBE_PATH="$<TARGET_FILE:nlos-h5probe>")

# nlos-image.so: image writing and reading through OpenImageIO (core/plugins/image_oiio.cpp), a plugin
# that core/image.cpp opens on the first image written or read, so that the 200-odd libraries of
# OpenImageIO's chain (codecs, OpenCV, ffmpeg, GStreamer, ...) load only in runs that write images.
# Beside the nlos executable; the library finds it at its built path (and otherwise beside the
# executable or the Python module, or at NLOS_IMAGE_PLUGIN: core/plugin.h).
nlos_plugin(nlos-image plugins/image_oiio.cpp nlos_core NLOS_IMAGE_PLUGIN_PATH PkgConfig::OIIO)
