# Multi-process tests: real world, agents and orchestrator processes on DDS.
# Each test gets its own DDS domain (and spawned runs their own discovery
# tag), so parallel ctest runs never see each other.
add_executable(test_agent test_agent.c)
target_link_libraries(test_agent PRIVATE sd_dds sd_build m)

find_program(JQ jq REQUIRED)
# The cases are system.sh's case_* functions: `system.sh --list` names them
# (with their timeouts); CMake re-runs when system.sh changes.
set(_sh ${CMAKE_CURRENT_SOURCE_DIR}/system.sh)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_sh})
execute_process(COMMAND ${_sh} --list OUTPUT_VARIABLE _out RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "system.sh --list exited with ${_rc}")
endif()
string(REPLACE "\n" ";" _lines "${_out}")
set(_domain 101)
foreach(_line IN LISTS _lines)
  if(_line STREQUAL "")
    continue()
  endif()
  separate_arguments(_f UNIX_COMMAND "${_line}")
  list(GET _f 0 _c)
  list(GET _f 1 _t)
  add_test(NAME system.${_c} COMMAND ${_sh} ${_c})
  set_tests_properties(system.${_c} PROPERTIES TIMEOUT ${_t}
    ENVIRONMENT "BIN=${CMAKE_BINARY_DIR}/bin;DOMAIN=${_domain};SCENARIOS=${CMAKE_SOURCE_DIR}/orchestrator/scenarios")
  math(EXPR _domain "${_domain} + 1")
endforeach()
