cmake_minimum_required(VERSION 3.20)
project(partix VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(PARTIX_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(PARTIX_TOP_LEVEL ON)
endif()

set(_partix_native_default OFF)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  set(_partix_native_default ON)
endif()
option(PARTIX_NATIVE "Build for the host CPU (-march=native)" ${_partix_native_default})
option(PARTIX_WERROR "Treat warnings in partix code as errors" OFF)
set(PARTIX_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address,undefined' or 'thread'")
option(PARTIX_BUILD_TESTS "Build the tests" ${PARTIX_TOP_LEVEL})
option(PARTIX_BUILD_BENCH "Build the benchmarks" ${PARTIX_TOP_LEVEL})
option(PARTIX_BUILD_CLI "Build the partix program" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(PartixWarnings)

find_package(TBB REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
# Random123 (header-only, no CMake package): its Philox generator is in a
# public header (core/rng.hpp).
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_package(tomlplusplus REQUIRED)
# Snapshots (HDF5's C API: Debian has no C++ wrapper worth the dependency)
# and pictures (libpng), both private to partix::scene.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PNG REQUIRED)
# Building plans drawn in SVG (crowds), private to partix::scene.
find_package(pugixml REQUIRED)

# The Python module (python/): on when pybind11 and Python's headers are
# found, except in the sanitizer builds (an instrumented extension needs the
# sanitizer runtime preloaded into python3). Debian's own interpreter, whose
# numpy the tests use; -DPython3_EXECUTABLE overrides.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
set(_partix_python_default OFF)
if(NOT PARTIX_SANITIZE)
  find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(pybind11_FOUND AND Python3_Development.Module_FOUND)
    set(_partix_python_default ON)
  endif()
endif()
option(PARTIX_PYTHON "Build the partix Python module (pybind11)" ${_partix_python_default})
if(PARTIX_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  # The libraries go into a shared extension module.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Runs past one machine (engine/mpi, partix::mpi, include/partix/mpi):
# Debian's OpenMPI. On when found, except in the sanitizer builds (neither
# sanitizer sees inside an uninstrumented libmpi, and OpenMPI's own
# allocations at exit read as leaks).
set(_partix_mpi_default OFF)
if(NOT PARTIX_SANITIZE)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C bindings only: the C++ ones left MPI-3
  find_package(MPI QUIET COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(_partix_mpi_default ON)
  endif()
endif()
option(PARTIX_MPI "Build the MPI engine (partix::mpi) and mpirun support in partix" ${_partix_mpi_default})
if(PARTIX_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

add_subdirectory(engine)
if(PARTIX_PYTHON)
  add_subdirectory(python)
endif()

# The API reference: cmake --build build --target docs (Doxygen, warnings
# are errors; the test suite builds it when doxygen is installed, so this
# comes before tests/).
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  configure_file(${PROJECT_SOURCE_DIR}/docs/Doxyfile.in ${PROJECT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(docs
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/docs
    COMMAND ${DOXYGEN_EXECUTABLE} ${PROJECT_BINARY_DIR}/Doxyfile
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    COMMENT "API reference (Doxygen) into ${PROJECT_BINARY_DIR}/docs/html"
    VERBATIM)
endif()


if(PARTIX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PARTIX_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(PartixInstall)
