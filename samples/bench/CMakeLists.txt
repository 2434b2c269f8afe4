# Google Benchmark programs (docs/benchmarks.md): speed against accuracy, scaling, decomposition.
# Build in Release; results go to samples/bench/results/*.json, charts by chart.py.
dyad_require(benchmark libbenchmark-dev)

foreach(name bench_kinematics bench_scaling bench_batch)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dyad::dynamics benchmark::benchmark dyad_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endforeach()
