include(doctest)
# One test file per unit; all of them in one doctest executable.
file(GLOB DYAD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(dyad_tests main.cpp ${DYAD_TEST_SOURCES})
target_link_libraries(dyad_tests PRIVATE dyad::dynamics doctest::doctest dyad_warnings)
target_compile_definitions(dyad_tests PRIVATE DYAD_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
                                              DYAD_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
doctest_discover_tests(dyad_tests)
