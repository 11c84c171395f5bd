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
