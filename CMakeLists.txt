cmake_minimum_required(VERSION 3.22)
project(dyad VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DYAD_BUILD_TESTS "Build the doctest suite" ON)
option(DYAD_BUILD_SAMPLES "Build the dyad tool, demos and benchmarks" ON)
option(DYAD_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Python: Debian's interpreter (it has python3-numpy, python3-dask, ...), not another
# python3 that comes first on PATH; -DPython3_EXECUTABLE=... picks another one.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter (charts, tests, the Python module)")
endif()
# The Python module `dyad` (samples/python, docs/python.md): on by default when
# pybind11 (pybind11-dev) and the Python headers (python3-dev) are found.
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(Python3_Development.Module_FOUND AND pybind11_FOUND)
  set(dyad_python_default ON)
else()
  set(dyad_python_default OFF)
endif()
option(DYAD_BUILD_PYTHON "Build the Python module dyad (needs pybind11-dev and python3-dev)" ${dyad_python_default})

# A missing dependency stops the configure step naming the Debian package.
macro(dyad_require package debian)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "dyad needs ${package}: install the Debian package '${debian}' (apt-get install -y ${debian})")
  endif()
endmacro()

if(EMSCRIPTEN)
  # The WebAssembly build (preset `web`): the same libraries, the binding and the page.
  include(cmake/web-dependencies.cmake)
else()
  dyad_require(Eigen3 libeigen3-dev 3.4 NO_MODULE)
  dyad_require(Boost libboost-graph-dev 1.74 CONFIG COMPONENTS graph)
  dyad_require(fmt libfmt-dev)
  dyad_require(spdlog libspdlog-dev)
  dyad_require(yaml-cpp libyaml-cpp-dev)
  dyad_require(nlohmann_json nlohmann-json3-dev)  # strict JSON model files (header-only, private to core)
endif()

add_library(dyad_warnings INTERFACE)
target_compile_options(dyad_warnings INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 warns -Wrestrict inside libstdc++ for `"literal" + std::string` once inlined
# (GCC bug 105329, a known false positive); off for GCC 12 only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(dyad_warnings INTERFACE -Wno-restrict)
endif()

include(GNUInstallDirs)
add_subdirectory(core)
add_subdirectory(assur)
add_subdirectory(dynamics)

if(DYAD_BUILD_TESTS)
  enable_testing()
endif()

if(DYAD_BUILD_SAMPLES)
  dyad_require(CLI11 libcli11-dev)
  add_subdirectory(samples)
endif()

if(DYAD_BUILD_TESTS)
  dyad_require(doctest doctest-dev)
  add_subdirectory(tests)
endif()

if(EMSCRIPTEN)
  enable_testing()
  add_subdirectory(samples/web)
  return()  # the installation below is for the native libraries
endif()

# Installation: headers, libraries and dyadConfig.cmake for find_package(dyad).
include(CMakePackageConfigHelpers)
install(TARGETS dyad_core dyad_assur dyad_dynamics EXPORT dyadTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core/include/ assur/include/ dynamics/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT dyadTargets NAMESPACE dyad:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dyad)
configure_package_config_file(cmake/dyadConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/dyadConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dyad)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dyadConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dyadConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/dyadConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dyad)
