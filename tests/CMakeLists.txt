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
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
# The README's library program, extracted from README.md, built against the installed
# library the same way and run: it must print what the README shows.
add_test(NAME readme-library
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}" -DREADME=${PROJECT_SOURCE_DIR}/README.md
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/readme-library -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)

# Bad-input corpus (tests/bad/README.md): every file through check, report, analyze and
# draw of the dyad tool; exit code 2 and one line "dyad: error: FILE:LINE:COL: ..." each.
if(TARGET dyad)
  file(GLOB DYAD_BAD_INPUTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bad/*.yaml
       ${CMAKE_CURRENT_SOURCE_DIR}/bad/*.json ${CMAKE_CURRENT_SOURCE_DIR}/bad/*.bin)
  foreach(input ${DYAD_BAD_INPUTS})
    get_filename_component(name ${input} NAME)
    add_test(NAME "bad-input: ${name}"
             COMMAND ${CMAKE_COMMAND} -DDYAD=$<TARGET_FILE:dyad> -DINPUT=${input}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/bad/run.cmake)
  endforeach()
  # test_cli runs the tool and calls its library (exit codes, options, check's summary).
  add_dependencies(test_cli dyad)
  target_compile_definitions(test_cli PRIVATE DYAD_TOOL="$<TARGET_FILE:dyad>")
  target_link_libraries(test_cli PRIVATE dyad_cli)
  # test_honesty also runs the tool and scans every output format for nan/inf.
  add_dependencies(test_honesty dyad)
  target_compile_definitions(test_honesty PRIVATE DYAD_TOOL="$<TARGET_FILE:dyad>")
  target_link_libraries(test_honesty PRIVATE nlohmann_json::nlohmann_json)
endif()

# Independent reference (tests/reference/README.md): random models and the cases of reference/cases
# through `dyad analyze --json` / `report --json`, compared with a global body-coordinate
# solve written in Python from the documented conventions (numpy, PyYAML: Debian
# python3-numpy, python3-yaml). Debian's own interpreter is asked first.
if(TARGET dyad)
  find_program(DYAD_REFERENCE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT DYAD_REFERENCE_PYTHON)
    find_program(DYAD_REFERENCE_PYTHON NAMES python3)
  endif()
  set(reference_ok FALSE)
  if(DYAD_REFERENCE_PYTHON)
    execute_process(COMMAND ${DYAD_REFERENCE_PYTHON} -c "import numpy, yaml" RESULT_VARIABLE reference_import
                    OUTPUT_QUIET ERROR_QUIET)
    if(reference_import EQUAL 0)
      set(reference_ok TRUE)
    endif()
  endif()
  if(reference_ok)
    add_test(NAME "reference: random models"
             COMMAND ${DYAD_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check.py --dyad $<TARGET_FILE:dyad>
                     --seeds 30)
    add_test(NAME "reference: random models, global method"
             COMMAND ${DYAD_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check.py --dyad $<TARGET_FILE:dyad>
                     --seeds 10 --first 1000 --method global)
    add_test(NAME "reference: cases"
             COMMAND ${DYAD_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check.py --dyad $<TARGET_FILE:dyad>
                     --seeds 0 --cases ${CMAKE_CURRENT_SOURCE_DIR}/reference/cases)
    add_test(NAME "reference: harder kinds"
             COMMAND ${DYAD_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check.py --dyad $<TARGET_FILE:dyad>
                     --kinds long,bigchain,compound,inner,loads --seeds 2)
    set_tests_properties("reference: random models" "reference: random models, global method" "reference: cases"
                         "reference: harder kinds" PROPERTIES LABELS reference)
  else()
    add_test(NAME "reference: random models"
             COMMAND sh -c "echo 'reference: needs python3 with numpy and yaml (python3-numpy, python3-yaml)'; exit 77")
    set_tests_properties("reference: random models" PROPERTIES SKIP_RETURN_CODE 77 LABELS reference)
  endif()
endif()

# The README's tutorial (tests/docs/check_readme.py): its model is samples/offset-slider.yaml
# and every terminal session in it prints what the README shows.
if(TARGET dyad)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME readme-tutorial
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_readme.py --dyad $<TARGET_FILE:dyad>
                     --readme ${PROJECT_SOURCE_DIR}/README.md)
  endif()
endif()

# Fuzzing (tests/fuzz/): with clang, the libFuzzer harness and a 60 s run; otherwise the
# test is skipped (run tests/fuzz/run.sh for an instrumented clang build).
if(CMAKE_CXX_COMPILER_ID MATCHES Clang)
  add_subdirectory(fuzz)
else()
  add_test(NAME fuzz-model COMMAND sh -c "echo 'fuzz-model: needs clang (tests/fuzz/run.sh builds with it)'; exit 77")
  set_tests_properties(fuzz-model PROPERTIES SKIP_RETURN_CODE 77 LABELS fuzz)
endif()

# The program against Simbody (test_simbody_reference.cpp): with the benchmarks' Simbody
# four-bar when Simbody was found (samples/bench/CMakeLists.txt), else the test skips.
if(TARGET dyad_simbody_fourbar)
  find_package(Simbody QUIET)
  target_sources(test_simbody_reference PRIVATE $<TARGET_OBJECTS:dyad_simbody_fourbar>)
  target_include_directories(test_simbody_reference PRIVATE ${PROJECT_SOURCE_DIR}/samples/bench
                                                            ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(test_simbody_reference PRIVATE ${Simbody_LIBRARIES})
  target_compile_definitions(test_simbody_reference PRIVATE DYAD_HAVE_SIMBODY)
endif()
