# Google Benchmark programs (docs/benchmarks.md): speed against accuracy, scaling, decomposition.
# Build in Release; results go to samples/bench/results/*.json, charts by chart.py.
dyad_require(benchmark libbenchmark-dev)

foreach(name bench_kinematics bench_scaling bench_batch)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dyad::dynamics benchmark::benchmark dyad_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endforeach()
# The hand-written batched four-bar of bench_batch: without errno from sqrt its loop
# vectorises (SSE2) and its cos and sin are one sincos, as in the library's batch passes.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(bench_batch.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
endif()

# The four-bar in Simbody against the compiled program (optional: Debian libsimbody-dev).
# Simbody 3.7's headers need C++17 (its index types' operator== is ambiguous in C++20):
# the Simbody model is its own C++17 unit.
find_package(Simbody QUIET)
if(Simbody_FOUND)
  add_library(dyad_simbody_fourbar OBJECT simbody_fourbar.cpp)
  set_target_properties(dyad_simbody_fourbar PROPERTIES CXX_STANDARD 17)
  target_include_directories(dyad_simbody_fourbar SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
  target_link_libraries(dyad_simbody_fourbar PRIVATE dyad_warnings)
  add_executable(bench_simbody bench_simbody.cpp $<TARGET_OBJECTS:dyad_simbody_fourbar>)
  target_include_directories(bench_simbody PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(bench_simbody PRIVATE dyad::dynamics benchmark::benchmark dyad_warnings ${Simbody_LIBRARIES})
  message(STATUS "bench_simbody: Simbody ${Simbody_VERSION} found")
else()
  message(STATUS "bench_simbody: not built (Simbody not found: Debian package libsimbody-dev)")
endif()

# The tool end to end: analyze(), `dyad report` and the analyze writers against the kernels.
if(TARGET dyad_cli)
  add_executable(bench_tool bench_tool.cpp)
  target_link_libraries(bench_tool PRIVATE dyad_cli benchmark::benchmark dyad_warnings)
  target_include_directories(bench_tool PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(bench_tool PRIVATE DYAD_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
endif()
