# Physics and actuator tests (world/phys.h, world/act.h): one ctest per case.
add_executable(test_physics test_physics.c)
target_include_directories(test_physics PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_physics PRIVATE sd_world)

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
  wheel_momentum)
foreach(_c IN LISTS _physics_cases)
  add_test(NAME physics.${_c} COMMAND test_physics ${_c})
  set_tests_properties(physics.${_c} PROPERTIES TIMEOUT 60)
endforeach()

