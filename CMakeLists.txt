cmake_minimum_required(VERSION 3.20)
project(nlos_testbed VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every static library is position-independent, so the Python extension (python/) can link them.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# No fast-math: the estimators and FFT checks rely on IEEE semantics.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# AddressSanitizer + UndefinedBehaviorSanitizer over the whole tree (scripts/test.sh --sanitize
# builds build-asan with it): any UB report aborts the test that met it.
option(NLOS_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(NLOS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# Off by default (portable x86-64 binaries). On: the reconstruction library is compiled for this
# machine's CPU, which vectorises the RSD engine's product and transpose loops (benchmarks/README.md).
option(NLOS_NATIVE "Compile nlos_recon with -O3 -march=native" OFF)

find_package(PkgConfig REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Catch2 2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_library(FFTW3F_THREADS_LIB fftw3f_threads REQUIRED)
# MPI is optional: `nlos dataset` distributes items / scan points over ranks when it is built in.
find_package(MPI COMPONENTS C QUIET)
option(NLOS_MPI "Build the MPI mode of nlos dataset" ${MPI_C_FOUND})
if(NLOS_MPI AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "NLOS_MPI is ON but no MPI C library was found")
endif()

# The Python module (python/, `import nlos`): on by default when Python 3 (Debian's /usr/bin/python3,
# not a pyenv one earlier on PATH) and pybind11 are found. (tests/ uses NLOS_PYTHON for the
# interpreter's path, hence the option's longer name.)
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(nlos_python_default ON)
else()
  set(nlos_python_default OFF)
endif()
option(NLOS_PYTHON_MODULE "Build the Python module (python/, import nlos)" ${nlos_python_default})
if(NLOS_PYTHON_MODULE AND NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "NLOS_PYTHON_MODULE is ON but Python 3 (with headers) or pybind11 was not found")
endif()

add_compile_definitions(NLOS_VERSION="${PROJECT_VERSION}")

# nlos_module(name deps...): a static library of every .cpp in the current folder
# (an interface library while a folder has no sources yet).
function(nlos_module name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_link_libraries(${name} PUBLIC ${ARGN})
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

# nlos_plugin(name source opener define deps...): the plugin <build>/<name>.so (core/plugin.h), built
# from `source` with `deps`, its symbols hidden but for its entry point; the library `opener` that
# opens it is built after it and knows its built path as the macro `define`.
function(nlos_plugin name source opener define)
  add_library(${name} MODULE ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN})
  set_target_properties(${name} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                                           CXX_VISIBILITY_PRESET hidden)
  add_dependencies(${opener} ${name})
  target_compile_definitions(${opener} PRIVATE ${define}="$<TARGET_FILE:${name}>")
endfunction()

add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(recon)
add_subdirectory(analysis)
add_subdirectory(scenes)
add_subdirectory(dataset)
add_subdirectory(apps)
if(NLOS_PYTHON_MODULE)
  add_subdirectory(python)
endif()
add_subdirectory(benchmarks)

enable_testing()
add_subdirectory(tests)
