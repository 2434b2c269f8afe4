# The Python module `dyad` (docs/python.md): the extension `dyad._dyad` (pybind11) and the
# pure-Python package around it are assembled in ${CMAKE_CURRENT_BINARY_DIR}/dyad, so that
# `PYTHONPATH=build/release/samples/python python3 -c "import dyad"` works after a build;
# `cmake --install` puts the package into ${DYAD_PYTHON_INSTALL_DIR} under the prefix.
pybind11_add_module(_dyad MODULE NO_EXTRAS src/module.cpp src/table.cpp)
target_link_libraries(_dyad PRIVATE dyad::dynamics dyad_warnings)
set_target_properties(_dyad PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/dyad
                                       CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

set(DYAD_PYTHON_FILES __init__.py _study.py _dyad.pyi py.typed)
set(package_outputs)
foreach(file IN LISTS DYAD_PYTHON_FILES)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/dyad/${file}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/dyad/${file}
                             ${CMAKE_CURRENT_BINARY_DIR}/dyad/${file}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dyad/${file})
  list(APPEND package_outputs ${CMAKE_CURRENT_BINARY_DIR}/dyad/${file})
endforeach()
add_custom_target(dyad_python_package ALL DEPENDS ${package_outputs})
add_dependencies(_dyad dyad_python_package)

set(DYAD_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python package dyad (relative to the prefix)")
install(TARGETS _dyad LIBRARY DESTINATION ${DYAD_PYTHON_INSTALL_DIR}/dyad)
list(TRANSFORM DYAD_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/dyad/ OUTPUT_VARIABLE package_sources)
install(FILES ${package_sources} DESTINATION ${DYAD_PYTHON_INSTALL_DIR}/dyad)

# The C++ side of the Python benchmark (bench/bench_python.py): the same batched
# evaluation called from C++.
add_executable(bench_python_cpp bench/bench_python_cpp.cpp src/table.cpp)
target_include_directories(bench_python_cpp PRIVATE src)
target_link_libraries(bench_python_cpp PRIVATE dyad::dynamics dyad_warnings)

if(NOT DYAD_BUILD_TESTS)
  return()
endif()

# pytest (python3-pytest): the module, its error paths, threads, compiled programs, the CLI's JSON, the study.
set(python_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "DYAD_TOOL=$<TARGET_FILE:dyad>"
               "DYAD_SAMPLES=${PROJECT_SOURCE_DIR}/samples")
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy, pandas, distributed"
                RESULT_VARIABLE pytest_missing OUTPUT_QUIET ERROR_QUIET)
foreach(unit IN ITEMS module errors threads program cli_json study)
  if(pytest_missing)
    add_test(NAME python-${unit}
             COMMAND sh -c "echo 'python tests: need python3-pytest, python3-numpy, python3-pandas, python3-distributed'; exit 77")
    set_tests_properties(python-${unit} PROPERTIES SKIP_RETURN_CODE 77)
  else()
    add_test(NAME python-${unit}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${unit}.py)
  endif()
  set_tests_properties(python-${unit} PROPERTIES ENVIRONMENT "${python_env}" LABELS python)
endforeach()

# The package installed into a scratch prefix imports and loads a sample.
add_test(NAME python-installed
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPYTHON=${Python3_EXECUTABLE}
                 -DPACKAGE_DIR=${DYAD_PYTHON_INSTALL_DIR} -DSAMPLE=${PROJECT_SOURCE_DIR}/samples/fourbar.yaml
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/installed.cmake)
set_tests_properties(python-installed PROPERTIES LABELS python)

# The notebooks (samples/notebooks) run top to bottom (jupyter nbconvert, python3-nbconvert).
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import nbconvert, ipykernel, matplotlib, pandas, distributed"
                RESULT_VARIABLE notebooks_missing OUTPUT_QUIET ERROR_QUIET)
file(GLOB DYAD_NOTEBOOKS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/samples/notebooks/*.ipynb)
foreach(notebook IN LISTS DYAD_NOTEBOOKS)
  get_filename_component(name ${notebook} NAME_WE)
  if(notebooks_missing)
    add_test(NAME notebook-${name}
             COMMAND sh -c "echo 'notebooks: need python3-nbconvert, jupyter-notebook, python3-pandas, python3-distributed'; exit 77")
    set_tests_properties(notebook-${name} PROPERTIES SKIP_RETURN_CODE 77)
  else()
    add_test(NAME notebook-${name}
             COMMAND ${Python3_EXECUTABLE} -m nbconvert --to notebook --execute --ExecutePreprocessor.timeout=600
                     --output-dir ${CMAKE_CURRENT_BINARY_DIR}/notebooks ${notebook})
  endif()
  set_tests_properties(notebook-${name} PROPERTIES ENVIRONMENT "${python_env};PYDEVD_DISABLE_FILE_VALIDATION=1" LABELS python
                                                   WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/samples/notebooks)
endforeach()
