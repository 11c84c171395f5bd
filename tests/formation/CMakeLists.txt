# Formation planner tests (orchestrator/formation.h): optimal assignment
# against brute force, hexagon and honeycomb slot geometry and EHS port
# pairing, docking order, completion, load-time refusals.  Pure C, no DDS.
add_executable(test_formation ${CMAKE_CURRENT_LIST_DIR}/test_formation.c)
target_include_directories(test_formation PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_formation PRIVATE sd_formation m)

# One ctest per case (sd_test.h), each with a timeout.
set(_formation_cases
  hungarian_brute_force
  hungarian_not_greedy
  hungarian_errors
  hungarian_large
  assign_identity_cw
  assign_free_space_closed_form
  assign_cw_brute_force
  assign_errors
  hexagon_geometry
  honeycomb_geometry
  reach_limit
  order_connected
  complete_cases
  refuse_spacing
  refuse_ports
  refuse_count
  refuse_params
  deterministic)
foreach(_case IN LISTS _formation_cases)
  add_test(NAME formation.${_case} COMMAND test_formation ${_case})
  set_tests_properties(formation.${_case} PROPERTIES TIMEOUT 30)
endforeach()
