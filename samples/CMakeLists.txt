add_subdirectory(cli)

# samples/topology.cpp: decompose() and conditioning() in thirty lines.
add_executable(topology topology.cpp)
target_link_libraries(topology PRIVATE dyad::assur dyad_warnings)
target_compile_definitions(topology PRIVATE DYAD_DEFAULT_SAMPLE="${CMAKE_CURRENT_SOURCE_DIR}/fourbar.yaml")
add_test(NAME sample-topology COMMAND topology)
set_tests_properties(sample-topology PROPERTIES PASS_REGULAR_EXPRESSION "conditioning: O\n")

# The main job: the report on the default sample (workflow preset `demo` runs it).
add_test(NAME demo-report COMMAND dyad report ${CMAKE_CURRENT_SOURCE_DIR}/fourbar.yaml)
set_tests_properties(demo-report PROPERTIES LABELS demo)
