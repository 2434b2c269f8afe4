# The engine in WebAssembly (preset `web`): the binding, the static page and their tests.
# The page is assembled in build/web/page: index.html, app.js, style.css, samples.js (the
# models of samples/, embedded so that the page also opens from a folder) and dyad.js
# (the module, with the WebAssembly inlined: SINGLE_FILE, for the same reason).
set(DYAD_WEB_PAGE "${CMAKE_BINARY_DIR}/page")

add_executable(dyad_web binding.cpp analysis_arrays.cpp)
target_link_libraries(dyad_web PRIVATE dyad_dynamics dyad_warnings)
set_target_properties(dyad_web PROPERTIES OUTPUT_NAME dyad SUFFIX ".js" RUNTIME_OUTPUT_DIRECTORY "${DYAD_WEB_PAGE}")
target_link_options(dyad_web PRIVATE --bind -fexceptions -sMODULARIZE=1 -sEXPORT_NAME=createDyad -sSINGLE_FILE=1
                    -sALLOW_MEMORY_GROWTH=1 -sENVIRONMENT=web,node)

set(page_files index.html app.js drawing.js charts.js style.css)
set(page_outputs)
foreach(file IN LISTS page_files)
  add_custom_command(OUTPUT "${DYAD_WEB_PAGE}/${file}"
                     COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/page/${file}" "${DYAD_WEB_PAGE}/${file}"
                     DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/page/${file}")
  list(APPEND page_outputs "${DYAD_WEB_PAGE}/${file}")
endforeach()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB sample_models CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/samples/*.yaml")
add_custom_command(OUTPUT "${DYAD_WEB_PAGE}/samples.js"
                   COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/embed_samples.py" "${DYAD_WEB_PAGE}/samples.js"
                           ${sample_models}
                   DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/embed_samples.py" ${sample_models})
add_custom_target(dyad_web_page ALL DEPENDS ${page_outputs} "${DYAD_WEB_PAGE}/samples.js")
add_dependencies(dyad_web_page dyad_web)

# Tests: the module alone under Node, then the page in headless Chromium. Both compare
# with the native tool's JSON (build it first: `cmake --workflow --preset test` or
# `cmake --preset release && cmake --build --preset demo`).
set(DYAD_NATIVE_TOOL "${PROJECT_SOURCE_DIR}/build/release/samples/cli/dyad" CACHE FILEPATH
    "The native dyad tool whose JSON the web tests compare with")
find_program(DYAD_NODE node REQUIRED)
find_program(DYAD_CHROMIUM chromium)
add_test(NAME web-module
         COMMAND ${DYAD_NODE} --no-experimental-fetch "${CMAKE_CURRENT_SOURCE_DIR}/tests/module.test.mjs"
                 "${DYAD_WEB_PAGE}" "${DYAD_NATIVE_TOOL}" "${PROJECT_SOURCE_DIR}/samples")
add_test(NAME web-browser
         COMMAND ${DYAD_NODE} --no-experimental-fetch "${CMAKE_CURRENT_SOURCE_DIR}/tests/browser.test.mjs"
                 "${DYAD_WEB_PAGE}" "${DYAD_NATIVE_TOOL}" "${PROJECT_SOURCE_DIR}/samples" "${DYAD_CHROMIUM}"
                 "${CMAKE_BINARY_DIR}/web-page.png")
set_tests_properties(web-module web-browser PROPERTIES LABELS web TIMEOUT 300)
