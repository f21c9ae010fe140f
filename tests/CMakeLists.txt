# One Catch2 executable per tests/test_*.cpp, registered with CTest. The name's second word picks
# the libraries it links: test_render_* (render), test_recon_* (recon), test_analysis_* (analysis),
# test_scenes_* (scenes), test_cli_* (all, and runs the nlos executable), anything else core only.
add_library(nlos_catch_main STATIC catch_main.cpp)
find_package(ZLIB REQUIRED)  # tests/npz_file.h writes .npz members
target_link_libraries(nlos_catch_main PUBLIC Catch2::Catch2)
file(GLOB NLOS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${NLOS_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  set(libs nlos_core)
  if(name MATCHES "^test_render")
    set(libs nlos_render nlos_scenes)
  elseif(name MATCHES "^test_recon")
    set(libs nlos_recon)
  elseif(name MATCHES "^test_analysis")
    set(libs nlos_analysis nlos_recon)
  elseif(name MATCHES "^test_dataset")
    set(libs nlos_dataset)
  elseif(name MATCHES "^test_scenes")
    set(libs nlos_scenes)
  elseif(name MATCHES "^test_cli|^test_e2e")
    set(libs nlos_render nlos_recon nlos_analysis nlos_scenes nlos_dataset)
    add_dependencies(${name} nlos)
  endif()
  target_link_libraries(${name} PRIVATE nlos_catch_main nlos_core ${libs})
  if(name MATCHES "^test_capture_io|^test_capture_layouts|^test_capture_arrays|^test_cli_fuzz")
    # They write damaged files through the HDF5 and matio APIs directly (and .npz files with zlib).
    target_include_directories(${name} PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
    target_link_libraries(${name} PRIVATE ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES} PkgConfig::MATIO ZLIB::ZLIB)
  endif()
  if(name STREQUAL "test_capture_arrays")
    add_dependencies(${name} nlos)  # damaged .npz files go through `nlos convert`
  endif()
  target_compile_definitions(${name} PRIVATE NLOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" NLOS_EXE="$<TARGET_FILE:nlos>")
  add_test(NAME ${name} COMMAND ${name})
  # FFTW wisdom (core/fft.h) kept per build tree, so tests neither read nor write the user's cache.
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "NLOS_FFTW_WISDOM=${CMAKE_BINARY_DIR}/tests/fftw3f.wisdom")
endforeach()
# The fuzz test measures itself against a budget (2000+ mutants within 2 minutes): it runs alone,
# after the others, so their load does not decide its count.
set_tests_properties(test_cli_fuzz PROPERTIES RUN_SERIAL TRUE)
if(NLOS_MPI AND MPIEXEC_EXECUTABLE)
  # test_cli_dataset runs `<mpiexec> -np 2 nlos dataset ...` when it knows the launcher; Open MPI
  # also needs --oversubscribe on machines with fewer slots than ranks.
  execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE mpiexec_version ERROR_QUIET)
  set(mpiexec_flags "")
  if(mpiexec_version MATCHES "Open MPI|OpenRTE")
    set(mpiexec_flags "--oversubscribe")
  endif()
  target_compile_definitions(test_cli_dataset PRIVATE NLOS_MPIEXEC="${MPIEXEC_EXECUTABLE} ${mpiexec_flags}")
endif()

# Debian's interpreter, which has python3-h5py / -yaml / -numpy (a pyenv python on PATH may not).
find_program(NLOS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT NLOS_PYTHON)
  find_program(NLOS_PYTHON NAMES python3 REQUIRED)
endif()
add_test(NAME tal_compat COMMAND ${NLOS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tal_compat.py $<TARGET_FILE:nlos>)
set_tests_properties(tal_compat PROPERTIES ENVIRONMENT "NLOS_FFTW_WISDOM=${CMAKE_BINARY_DIR}/tests/fftw3f.wisdom")
