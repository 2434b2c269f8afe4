add_subdirectory(cli)

# The main job: the report on the default sample (workflow preset `demo` runs it).
add_test(NAME demo-report COMMAND dyad report ${CMAKE_CURRENT_SOURCE_DIR}/fourbar.yaml)
set_tests_properties(demo-report PROPERTIES LABELS demo)
