# Formation guidance mode machine tests (agents/gnc/guid.h) on scripted inputs.
add_executable(test_guid ${CMAKE_CURRENT_LIST_DIR}/test_guid.c)
target_include_directories(test_guid PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_guid PRIVATE sd_gnc m)

# One ctest per case (sd_test.h), each with a timeout.
set(_guid_cases
  transit_action
  settle_full
  turn_rule
  capture_retry
  deploy_failed
  breakaway
  early_latch
  capture_done_unlatched
  joined_rule
  wrong_peer
  hexagon
  undock
  bad_roles
  determinism
  names)
foreach(_case IN LISTS _guid_cases)
  add_test(NAME guid.${_case} COMMAND test_guid ${_case})
  set_tests_properties(guid.${_case} PROPERTIES TIMEOUT 30)
endforeach()
