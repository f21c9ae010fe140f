# One executable per benchmarks/bench_*.cpp.
file(GLOB NLOS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${NLOS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE nlos_core nlos_render nlos_recon nlos_analysis nlos_scenes CLI11::CLI11)
endforeach()
