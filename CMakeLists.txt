cmake_minimum_required(VERSION 3.20)
project(microscatter VERSION 0.1.0 DESCRIPTION "Light scattering at mixed scales" LANGUAGES CXX)

option(MICROSCATTER_BUILD_TESTS "Build the unit and statistical tests" ON)
option(MICROSCATTER_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(MICROSCATTER_ENABLE_OPENCL "Build the OpenCL backends" ON)
option(MICROSCATTER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MICROSCATTER_WERROR "Treat compiler warnings as errors" OFF)
# bsdfgen across MPI ranks (mpirun -np N bsdfgen run ...): OpenMPI from Debian.
# Without it bsdfgen computes every slice in one process (--shard and merge
# still split a run across machines).
find_package(MPI COMPONENTS CXX QUIET)
option(MICROSCATTER_ENABLE_MPI "bsdfgen run across MPI ranks" ${MPI_CXX_FOUND})
if(MICROSCATTER_ENABLE_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "MICROSCATTER_ENABLE_MPI is on but MPI was not found (Debian: libopenmpi-dev)")
endif()
# Python bindings (python/): on when pybind11, the interpreter's headers and
# numpy are found. Debian's interpreter is /usr/bin/python3 (a python3 earlier
# on PATH may lack numpy), so it is the default there.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the bindings")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(Python_FOUND AND pybind11_FOUND)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy"
                  RESULT_VARIABLE microscatter_numpy_missing OUTPUT_QUIET ERROR_QUIET)
endif()
if(Python_FOUND AND pybind11_FOUND AND NOT microscatter_numpy_missing)
  set(microscatter_python_default ON)
else()
  set(microscatter_python_default OFF)
endif()
option(MICROSCATTER_BUILD_PYTHON "Build the Python module (pybind11)" ${microscatter_python_default})

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(MicroscatterTargets)
include(MicroscatterDependencies)
# mie: Ceres (trust-region fits, covariance); linked privately by microscatter::mie.
find_package(Ceres REQUIRED)

if(MICROSCATTER_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

add_subdirectory(libs)
add_subdirectory(apps)
if(MICROSCATTER_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "MICROSCATTER_BUILD_PYTHON needs pybind11 (Debian: pybind11-dev python3-dev)")
  endif()
  add_subdirectory(python)
endif()
if(MICROSCATTER_BUILD_TESTS)
  add_subdirectory(tests)
endif()

microscatter_install_package()
