file(GLOB_RECURSE DYAD_DYNAMICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dyad_dynamics ${DYAD_DYNAMICS_SOURCES})
add_library(dyad::dynamics ALIAS dyad_dynamics)
set_target_properties(dyad_dynamics PROPERTIES EXPORT_NAME dynamics POSITION_INDEPENDENT_CODE ON)
target_include_directories(dyad_dynamics PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dyad_dynamics PUBLIC dyad_assur PRIVATE $<BUILD_INTERFACE:dyad_warnings>)
# Parallel batches (dyad/dynamics/batch.hpp) with oneTBB (Debian libtbb-dev): on when it is
# found; the WebAssembly build has no TBB and runs every batch serially, as -DDYAD_PARALLEL=OFF.
if(EMSCRIPTEN)
  set(dyad_parallel_default OFF)
else()
  find_package(TBB CONFIG QUIET)
  set(dyad_parallel_default ${TBB_FOUND})
endif()
option(DYAD_PARALLEL "Run batches on several threads with oneTBB (libtbb-dev)" ${dyad_parallel_default})
if(DYAD_PARALLEL)
  dyad_require(TBB libtbb-dev CONFIG)
  target_link_libraries(dyad_dynamics PRIVATE TBB::tbb)
  target_compile_definitions(dyad_dynamics PRIVATE DYAD_HAS_TBB)
endif()
# The batch's group-major passes compute the crank and RRR kernels' expressions in other
# loops: no floating-point contraction in any of these units (bitwise the same values on
# targets with FMA), and no errno from sqrt in the passes (their square root vectorises).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/patterns/crank.cpp src/patterns/rrr.cpp PROPERTIES COMPILE_OPTIONS
                                                                                "-ffp-contract=off")
  set_source_files_properties(src/batch_blocks.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
endif()
