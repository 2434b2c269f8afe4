include(doctest)
# One test file per unit, each its own executable (a unit's tests build and run alone).
add_library(dyad_test_main OBJECT main.cpp)
target_link_libraries(dyad_test_main PRIVATE doctest::doctest)
file(GLOB DYAD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${DYAD_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source} $<TARGET_OBJECTS:dyad_test_main>)
  target_link_libraries(${name} PRIVATE dyad::dynamics doctest::doctest dyad_warnings)
  target_compile_definitions(${name} PRIVATE DYAD_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
                                             DYAD_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  doctest_discover_tests(${name} TEST_PREFIX "${name}: ")
endforeach()

# find_package(dyad) from the install tree builds a tiny consumer.
add_test(NAME install-consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
