# Navigation EKF and tier selection tests (agents/nav/ekf.h).
add_executable(test_ekf ${CMAKE_CURRENT_LIST_DIR}/test_ekf.c)
target_include_directories(test_ekf PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_ekf PRIVATE sd_nav)

# One ctest per case (sd_test.h), each with a timeout.
set(_nav_cases
  cw_propagation
  thrust_rotating_body
  cov_transition
  nees_consistency
  nees_detects_mismatch
  tier_switching
  approach_vision
  update_closed_form
  jacobians_fd
  gate_reject
  bad_inputs
  determinism)
foreach(_case IN LISTS _nav_cases)
  add_test(NAME nav.${_case} COMMAND test_ekf ${_case})
  set_tests_properties(nav.${_case} PROPERTIES TIMEOUT 60)
endforeach()

# Navigation module tests (agents/nav/nav.h): truth pass-through and the
# estimated mode against a simulated truth.
add_executable(test_nav ${CMAKE_CURRENT_LIST_DIR}/test_nav.c)
target_include_directories(test_nav PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_nav PRIVATE sd_nav)
set(_navmod_cases
  est_pair_hold
  est_pair_solo
  est_pair_latched
  est_tier_range
  truth_passthrough
  est_init_rules
  est_stale_and_gaps
  est_bad_inputs
  est_determinism)
foreach(_case IN LISTS _navmod_cases)
  add_test(NAME nav.${_case} COMMAND test_nav ${_case})
  set_tests_properties(nav.${_case} PROPERTIES TIMEOUT 60)
endforeach()
