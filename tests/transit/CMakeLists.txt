# Planner-flown transit tests (agents/gnc/transit.h).
add_executable(test_transit ${CMAKE_CURRENT_LIST_DIR}/test_transit.c)
target_include_directories(test_transit PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_transit PRIVATE sd_transit m)

# One ctest per case (sd_test.h), each with a timeout.
set(_transit_cases
  ref_matches_cw
  free_space_rest_to_rest
  obstacles_from_partners
  keepout_with_swarm
  replan_on_moving_obstacle
  replan_budget
  fallback
  fallback_straight_free_space
  bad_inputs
  determinism)
foreach(_case IN LISTS _transit_cases)
  add_test(NAME transit.${_case} COMMAND test_transit ${_case})
  set_tests_properties(transit.${_case} PROPERTIES TIMEOUT 60)
endforeach()
