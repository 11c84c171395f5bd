# Physics and actuator tests (world/phys.h, world/act.h, world/ehs_act.h):
# one ctest per case.
add_executable(test_physics test_physics.c)
target_include_directories(test_physics PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_physics PRIVATE sd_world)
# scn_mass_properties: the uniform-box reference of ehs_folded_is_rigid.
target_link_libraries(test_physics PRIVATE sd_scenario)

set(_physics_cases
  free_body_conservation
  constant_force
  principal_torque
  com_offset_spin
  state_round_trip
  determinism
  act_saturation
  act_wheel_capacity
  act_accounting
  act_validation
  wheel_momentum
  ehs_momentum_passive_bus
  ehs_mass_distribution
  ehs_folded_is_rigid
  ehs_frozen_is_exact
  ehs_port_frozen_is_exact
  ehs_port_frozen_in_orbit
  ehs_freeze_ports_momentum
  ehs_freeze_ports_latched
  ehs_freeze_ports_args
  ehs_freeze_ports_determinism
  ehs_freeze_ports_contacts
  orbit_cw_free_drift
  latch_rigid_and_conserving
  latch_slips_when_overloaded
  latch_loop_stable
  contact_tip_to_tip
  ehs_limits
  ehs_act_saturation
  ehs_act_friction_power
  ehs_act_brake
  ehs_act_accounting
  ehs_determinism)
foreach(_c IN LISTS _physics_cases)
  add_test(NAME physics.${_c} COMMAND test_physics ${_c})
  set_tests_properties(physics.${_c} PROPERTIES TIMEOUT 60)
endforeach()
