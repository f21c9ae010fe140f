# The Python module: the extension nlos._nlos (pybind11) and the pure-Python package nlos, laid out
# together in <build>/python/nlos so that `PYTHONPATH=<build>/python python3 -c 'import nlos'` works.
# The top-level CMakeLists.txt finds Python3 (Debian's /usr/bin/python3) and pybind11 and adds this
# folder when NLOS_PYTHON_MODULE is ON.
set(NLOS_PY_DIR ${CMAKE_CURRENT_BINARY_DIR}/nlos)

file(GLOB NLOS_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_nlos MODULE NO_EXTRAS ${NLOS_PY_SOURCES})
target_include_directories(_nlos PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_nlos PRIVATE nlos_core nlos_render nlos_recon nlos_analysis nlos_scenes)
set_target_properties(_nlos PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${NLOS_PY_DIR})
# The library's symbols (and those of every static archive) stay inside the module, as pybind11's
# own code does: the module exports PyInit__nlos and a few weak template instances, not 850
# symbols that another extension module carrying the same code could clash with.
target_link_options(_nlos PRIVATE -Wl,--exclude-libs,ALL)

# The pure-Python package, copied beside the extension on every build where it changed.
file(GLOB NLOS_PY_PACKAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nlos/*.py)
set(copied)
foreach(f ${NLOS_PY_PACKAGE})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${NLOS_PY_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${NLOS_PY_DIR}/${name}
                     DEPENDS ${f} COMMENT "python/nlos/${name}")
  list(APPEND copied ${NLOS_PY_DIR}/${name})
endforeach()
# The image plugin (core/CMakeLists.txt) beside the extension too, so that a copied package finds it.
add_custom_command(OUTPUT ${NLOS_PY_DIR}/nlos-image.so
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:nlos-image> ${NLOS_PY_DIR}/nlos-image.so
                   DEPENDS nlos-image COMMENT "python/nlos/nlos-image.so")
list(APPEND copied ${NLOS_PY_DIR}/nlos-image.so)
add_custom_target(nlos_python ALL DEPENDS ${copied} _nlos)

# pytest, registered with CTest (python/tests/). The tests run the nlos executable for the CLI
# comparisons, and keep FFTW wisdom in the build tree as tests/ does.
enable_testing()
add_test(NAME python_pytest
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(python_pytest PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};NLOS_EXE=$<TARGET_FILE:nlos>;NLOS_SOURCE_DIR=${PROJECT_SOURCE_DIR};NLOS_FFTW_WISDOM=${CMAKE_CURRENT_BINARY_DIR}/fftw3f.wisdom;NLOS_FFT_PLANNER=estimate"
  TIMEOUT 600)
add_dependencies(nlos_python nlos)
