# Dependencies of the WebAssembly build (Emscripten), all from Debian:
# - Eigen, Boost.Graph, fmt and spdlog are used header-only from the Debian packages
#   (libeigen3-dev, libboost-graph-dev, libfmt-dev, libspdlog-dev). Only their own
#   directories are linked into one include folder: -I/usr/include would put the host's C
#   library headers before Emscripten's.
# - yaml-cpp is compiled from Debian's source package (`apt-get source yaml-cpp`, which
#   needs a deb-src line for the Debian mirror; samples/web/ci.sh adds it), unpacked into
#   the build folder at configure time and built with the same toolchain.
set(DYAD_WEB_HOST_INCLUDE "/usr/include" CACHE PATH "Where the Debian -dev packages put their headers")
set(DYAD_WEB_DEPS "${CMAKE_BINARY_DIR}/_deps")
set(DYAD_WEB_INCLUDE "${DYAD_WEB_DEPS}/include")
file(MAKE_DIRECTORY "${DYAD_WEB_INCLUDE}")
foreach(entry IN ITEMS "eigen3/Eigen:Eigen:libeigen3-dev" "boost:boost:libboost-graph-dev" "fmt:fmt:libfmt-dev"
                       "spdlog:spdlog:libspdlog-dev"
                       "nlohmann:nlohmann:nlohmann-json3-dev")
  string(REPLACE ":" ";" parts "${entry}")
  list(GET parts 0 from)
  list(GET parts 1 to)
  list(GET parts 2 debian)
  if(NOT EXISTS "${DYAD_WEB_HOST_INCLUDE}/${from}")
    message(FATAL_ERROR "the web build needs ${DYAD_WEB_HOST_INCLUDE}/${from}: install the Debian package '${debian}' (apt-get install -y ${debian})")
  endif()
  if(NOT EXISTS "${DYAD_WEB_INCLUDE}/${to}")
    file(CREATE_LINK "${DYAD_WEB_HOST_INCLUDE}/${from}" "${DYAD_WEB_INCLUDE}/${to}" SYMBOLIC)
  endif()
endforeach()

add_library(dyad_web_headers INTERFACE)
target_include_directories(dyad_web_headers SYSTEM INTERFACE "${DYAD_WEB_INCLUDE}")
target_compile_definitions(dyad_web_headers INTERFACE FMT_HEADER_ONLY SPDLOG_HEADER_ONLY SPDLOG_FMT_EXTERNAL
                                                      SPDLOG_NO_THREAD_ID SPDLOG_NO_TLS)
foreach(target IN ITEMS Eigen3::Eigen Boost::graph fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json)
  add_library(${target} ALIAS dyad_web_headers)
endforeach()

# yaml-cpp from Debian's source package.
file(GLOB DYAD_YAML_SOURCE LIST_DIRECTORIES true "${DYAD_WEB_DEPS}/yaml-cpp-*")
if(NOT DYAD_YAML_SOURCE)
  message(STATUS "Fetching Debian's source package of yaml-cpp (apt-get source yaml-cpp)")
  execute_process(COMMAND apt-get source yaml-cpp WORKING_DIRECTORY "${DYAD_WEB_DEPS}"
                  RESULT_VARIABLE status OUTPUT_VARIABLE output ERROR_VARIABLE output)
  file(GLOB DYAD_YAML_SOURCE LIST_DIRECTORIES true "${DYAD_WEB_DEPS}/yaml-cpp-*")
  if(NOT status EQUAL 0 OR NOT DYAD_YAML_SOURCE)
    message(FATAL_ERROR "the web build compiles yaml-cpp from Debian's source package, but 'apt-get source yaml-cpp' failed:\n${output}\n"
                        "It needs dpkg-dev and a deb-src line for the Debian mirror (samples/web/ci.sh adds both).")
  endif()
endif()
list(GET DYAD_YAML_SOURCE 0 DYAD_YAML_SOURCE)
set(YAML_CPP_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(YAML_CPP_BUILD_TOOLS OFF CACHE BOOL "" FORCE)
set(YAML_CPP_BUILD_CONTRIB OFF CACHE BOOL "" FORCE)
set(YAML_CPP_INSTALL OFF CACHE BOOL "" FORCE)
set(YAML_BUILD_SHARED_LIBS OFF CACHE BOOL "" FORCE)
add_subdirectory("${DYAD_YAML_SOURCE}" "${DYAD_WEB_DEPS}/yaml-cpp-build" EXCLUDE_FROM_ALL SYSTEM)
