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
