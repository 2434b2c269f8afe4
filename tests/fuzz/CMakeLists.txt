# libFuzzer harness (clang only): fuzz_model, and the CTest test `fuzz-model` running it for
# 60 s seeded with samples/*.yaml and tests/bad/*. For a build whose libraries are
# instrumented too (coverage feedback inside dyad), use tests/fuzz/run.sh.
set(DYAD_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_executable(fuzz_model fuzz_model.cpp)
target_link_libraries(fuzz_model PRIVATE dyad::dynamics dyad_warnings)
target_compile_options(fuzz_model PRIVATE ${DYAD_FUZZ_FLAGS})
target_link_options(fuzz_model PRIVATE ${DYAD_FUZZ_FLAGS})

set(DYAD_FUZZ_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${DYAD_FUZZ_WORK}/corpus ${DYAD_FUZZ_WORK}/artifacts)
add_test(NAME fuzz-model
         COMMAND fuzz_model -max_total_time=60 -timeout=10 -rss_limit_mb=2048 -max_len=8192
                 -dict=${CMAKE_CURRENT_SOURCE_DIR}/model.dict -artifact_prefix=${DYAD_FUZZ_WORK}/artifacts/
                 ${DYAD_FUZZ_WORK}/corpus ${PROJECT_SOURCE_DIR}/samples ${PROJECT_SOURCE_DIR}/tests/bad)
set_tests_properties(fuzz-model PROPERTIES TIMEOUT 180 LABELS fuzz)
