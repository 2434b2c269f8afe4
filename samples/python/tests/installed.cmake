# Installs the build tree into a scratch prefix and imports the package from there.
# Called by CTest with -DBUILD_DIR, -DPYTHON, -DPACKAGE_DIR, -DSAMPLE, -DWORK_DIR.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR} RESULT_VARIABLE result
                OUTPUT_QUIET)
if(result)
  message(FATAL_ERROR "cmake --install failed: ${result}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${WORK_DIR}/${PACKAGE_DIR} ${PYTHON} -c
                        "import dyad, sys; m = dyad.load(sys.argv[1]); print(dyad.__file__, m.name, len(m.analyze()))"
                        ${SAMPLE}
                WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE result OUTPUT_VARIABLE output)
message("${output}")
if(result)
  message(FATAL_ERROR "importing the installed package failed: ${result}")
endif()
if(NOT output MATCHES "^${WORK_DIR}/${PACKAGE_DIR}/dyad/__init__.py Four-bar driven at the crank \\(paper Fig. 2\\) 49\n")
  message(FATAL_ERROR "the package imported is not the installed one, or its analysis is wrong")
endif()
