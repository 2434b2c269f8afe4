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

# The Python module, its tests and notebooks (samples/python, samples/notebooks).
if(DYAD_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The browser page (samples/web, docs/web.md): where Debian's emscripten and chromium are
# installed, the native suite also builds the engine in WebAssembly and the page (preset
# `web`, into build/web) and runs their Node and headless-Chromium tests, as one test.
find_program(DYAD_EMCMAKE emcmake)
find_program(DYAD_CHROMIUM chromium)
if(DYAD_EMCMAKE AND DYAD_CHROMIUM)
  set(dyad_web_default ON)
else()
  set(dyad_web_default OFF)
endif()
option(DYAD_TEST_WEB "Build and test the WebAssembly engine and the page from the native test suite" ${dyad_web_default})
if(DYAD_TEST_WEB)
  add_test(NAME web-page COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs ${CMAKE_COMMAND} --workflow
                                 --preset web WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(web-page PROPERTIES LABELS web TIMEOUT 2400)
endif()

# Benchmarks (samples/bench): speed vs accuracy, scaling, decomposition cost.
if(DYAD_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Every teaching sample: `dyad report` must succeed (exit 0), except those whose sweep
# crosses a dead point of an actuator (exit 1 exactly): the folding shelf (the hand's
# force), the slider-crank (the piston force at the crank's dead centres, steps 18 and 54),
# and between two steps: the coupler-driven four-bar (the push, between steps 19 and 20) and
# the quick-return (the lever's motor where the lever turns back).
set(DYAD_SAMPLES fourbar offset-slider stephenson3 stephenson3-aux pingpong shelf-alias watt2 triad five-bar)
set(DYAD_DEAD_POINT_SAMPLES shelf slider-crank fourbar-coupler quick-return)
foreach(sample IN LISTS DYAD_SAMPLES)
  add_test(NAME sample-${sample} COMMAND dyad report ${CMAKE_CURRENT_SOURCE_DIR}/${sample}.yaml)
  set_tests_properties(sample-${sample} PROPERTIES LABELS samples)
endforeach()
foreach(sample IN LISTS DYAD_DEAD_POINT_SAMPLES)
  add_test(NAME sample-${sample}
           COMMAND sh -c "\"$1\" report \"$2\" >/dev/null; test $? -eq 1" sh $<TARGET_FILE:dyad>
                   ${CMAKE_CURRENT_SOURCE_DIR}/${sample}.yaml)
  set_tests_properties(sample-${sample} PROPERTIES LABELS samples)
endforeach()

# `dyad draw` writes well-formed SVG for every sample (a still picture with forces, and an
# animation); samples/check_svg.py also checks that the still picture's labels do not
# overlap and that every animated attribute has one value per frame and moves without
# jumps. Draw exits 1 for the samples whose sweep has a dead point, and still writes the picture.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(sample IN LISTS DYAD_SAMPLES DYAD_DEAD_POINT_SAMPLES)
    foreach(kind IN ITEMS still animated)
      set(svg ${CMAKE_CURRENT_BINARY_DIR}/draw-${sample}-${kind}.svg)
      if(kind STREQUAL "still")
        set(flags --forces)
      else()
        set(flags --animate)
      endif()
      add_test(NAME draw-${sample}-${kind}
               COMMAND sh -c "\"$1\" draw \"$2\" --svg \"$3\" ${flags}; test $? -le 1 && \"$4\" \"$5\" \"$3\""
                       sh $<TARGET_FILE:dyad> ${CMAKE_CURRENT_SOURCE_DIR}/${sample}.yaml ${svg} ${Python3_EXECUTABLE}
                       ${CMAKE_CURRENT_SOURCE_DIR}/check_svg.py)
      set_tests_properties(draw-${sample}-${kind} PROPERTIES LABELS samples)
    endforeach()
  endforeach()
endif()

# samples/plot.py marks the dead points dyad found (at a step and between steps, from the
# CSV's dead-point columns); skipped where the interpreter has no matplotlib. Debian's own
# interpreter is asked first (it has python3-matplotlib).
find_program(DYAD_PLOT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DYAD_PLOT_PYTHON AND Python3_Interpreter_FOUND)
  set(DYAD_PLOT_PYTHON ${Python3_EXECUTABLE})
endif()
if(DYAD_PLOT_PYTHON)
  add_test(NAME plot-dead-points
           COMMAND sh -c "\"$2\" -c 'import matplotlib' 2>/dev/null || exit 77; \"$1\" analyze \"$3\" --csv \"$4\"; \"$2\" \"$5\" \"$4\" --out \"$6\""
                   sh $<TARGET_FILE:dyad> ${DYAD_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/quick-return.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/plot-quick-return.csv ${CMAKE_CURRENT_SOURCE_DIR}/plot.py
                   ${CMAKE_CURRENT_BINARY_DIR}/plot-quick-return.png)
  set_tests_properties(plot-dead-points PROPERTIES LABELS samples SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "dead points of leverMotor at 216\\.82, 323\\.12 deg")
endif()
