# Every test program lists its own cases (`prog --list`, sd_test.h); after
# each build of it sd_register_cases turns that list into one ctest per case, so
# a case cannot exist in C and be missing from ctest.
#
#   sd_register_cases(test_gnc gnc [TIMEOUT 30] [PROPERTIES key value ...])
#
# TIMEOUT is the default per case [s]; a case listed as "name seconds"
# (SD_CASE_T) has its own.
set(SD_LIST_CASES_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/sd_list_cases.cmake)
function(sd_register_cases target prefix)
  cmake_parse_arguments(A "" "TIMEOUT" "PROPERTIES" ${ARGN})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 30)
  endif()
  string(REPLACE ";" "|" _props "${A_PROPERTIES}")
  set(_list ${CMAKE_CURRENT_BINARY_DIR}/${target}_cases.cmake)
  set(_incl ${CMAKE_CURRENT_BINARY_DIR}/${target}_include.cmake)
  add_custom_command(OUTPUT ${_list}
    COMMAND ${CMAKE_COMMAND} -D PROG=$<TARGET_FILE:${target}> -D PREFIX=${prefix}
            -D TIMEOUT=${A_TIMEOUT} -D PROPS=${_props} -D OUT=${_list}
            -P ${SD_LIST_CASES_SCRIPT}
    DEPENDS ${target} ${SD_LIST_CASES_SCRIPT}
    COMMENT "Listing the cases of ${target}"
    VERBATIM)
  add_custom_target(${target}_cases ALL DEPENDS ${_list})
  file(WRITE ${_incl}
    "if(EXISTS \"${_list}\")\n  include(\"${_list}\")\nelse()\n"
    "  add_test(${prefix}.NOT_BUILT ${CMAKE_COMMAND} -E false)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_incl})
endfunction()

add_subdirectory(gnc)
add_subdirectory(ehs)
add_subdirectory(scenario)
add_subdirectory(physics)
add_subdirectory(scissor)
add_subdirectory(system)
add_subdirectory(magnet)
add_subdirectory(orbit)
add_subdirectory(sensors)
add_subdirectory(dock)
add_subdirectory(world)
add_subdirectory(formation)
add_subdirectory(planner)
add_subdirectory(nav)
add_subdirectory(guid)
add_subdirectory(transit)
add_subdirectory(orchestrator)
add_subdirectory(campaign)
add_subdirectory(fsw)
add_subdirectory(bench)
add_subdirectory(layout)
add_subdirectory(diff)
add_subdirectory(fuzz)
add_subdirectory(pkg)
