# Orbit module tests (world/orbit.h): CW dynamics, frames, gravity-gradient
# torque, CW targeting.  Pure C, no Bullet or DDS calls (sd_world is linked
# for orbit.c only).
add_executable(test_orbit ${CMAKE_CURRENT_LIST_DIR}/test_orbit.c)
target_include_directories(test_orbit PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_orbit PRIVATE sd_world m)

# One ctest per case (sd_test.h), each with a timeout.
set(_orbit_cases
  mean_motion_500km
  params_errors
  rk4_vs_cw
  cw_ode_fd
  cw_invariants
  cw_special_cases
  frames_roundtrip
  frames_kinematics
  field_vs_gravity
  gg_torque_aligned
  gg_torque_pitch
  gg_torque_brute_force
  field_cached_is_exact
  transfer_hand
  transfer_lands
  errors)
foreach(_case IN LISTS _orbit_cases)
  add_test(NAME orbit.${_case} COMMAND test_orbit ${_case})
  set_tests_properties(orbit.${_case} PROPERTIES TIMEOUT 30)
endforeach()
