# Runs one file of the bad-input corpus through every command of the dyad tool and checks
# the contract of tests/bad/README.md:
#   cmake -DDYAD=path/to/dyad -DINPUT=tests/bad/NAME -P tests/bad/run.cmake
# - bad input (every file but exit1-*): each of check, report, analyze, draw exits 2 and
#   prints exactly one line on stderr, "dyad: error: .../bad/NAME:LINE:COLUMN: ...";
# - exit1-* (valid input whose analysis fails): check exits 0, report and analyze exit 1,
#   draw exits 1 or 2 (never a crash; 2 is findings F4 in /work/notes/h7-findings.md).
# A command that takes more than 60 s counts as a hang.
cmake_minimum_required(VERSION 3.22)
if(NOT DYAD OR NOT INPUT)
  message(FATAL_ERROR "usage: cmake -DDYAD=<dyad executable> -DINPUT=<corpus file> -P run.cmake")
endif()
get_filename_component(name "${INPUT}" NAME)
string(REGEX REPLACE "([][+.*()^$?|\\\\])" "\\\\\\1" quoted "${name}")
set(located "^dyad: error: .*bad/${quoted}:[0-9]+:[0-9]+: [^\n]+$")

set(failures "")
macro(expect command expected_codes located_required)
  execute_process(COMMAND "${DYAD}" ${command} "${INPUT}" ${ARGN}
                  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
  string(REGEX REPLACE "\n$" "" err "${err}")
  set(what "dyad ${command} ${name}: exit '${code}', stderr '${err}'")
  list(FIND ${expected_codes} "${code}" found)
  if(found EQUAL -1)
    string(REPLACE ";" " or " wanted "${${expected_codes}}")
    string(APPEND failures "  ${what}: expected exit ${wanted}\n")
  elseif(${located_required} AND NOT err MATCHES "${located}")
    string(APPEND failures "  ${what}: expected one line 'dyad: error: ...bad/${name}:LINE:COLUMN: ...'\n")
  endif()
endmacro()

if(name MATCHES "^exit1-")
  set(zero 0)
  set(one 1)
  set(one_or_two 1 2)
  expect(check zero FALSE)
  expect(report one FALSE)
  expect(analyze one FALSE)
  expect(draw one_or_two FALSE --svg /dev/null)
else()
  set(two 2)
  expect(check two TRUE)
  expect(report two TRUE)
  expect(analyze two TRUE)
  expect(draw two TRUE --svg /dev/null)
endif()

if(NOT failures STREQUAL "")
  message(FATAL_ERROR "bad input ${name} not rejected as documented:\n${failures}")
endif()
message(STATUS "${name}: rejected as documented")
