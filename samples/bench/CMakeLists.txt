# Google Benchmark programs (docs/benchmarks.md): speed against accuracy, scaling, decomposition.
# Build in Release; results go to samples/bench/results/*.json, charts by chart.py.
dyad_require(benchmark libbenchmark-dev)

foreach(name bench_kinematics bench_scaling)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dyad::dynamics benchmark::benchmark dyad_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endforeach()

# The tool end to end: analyze(), `dyad report` and the analyze writers against the kernels.
if(TARGET dyad_cli)
  add_executable(bench_tool bench_tool.cpp)
  target_link_libraries(bench_tool PRIVATE dyad_cli benchmark::benchmark dyad_warnings)
  target_include_directories(bench_tool PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(bench_tool PRIVATE DYAD_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
endif()
