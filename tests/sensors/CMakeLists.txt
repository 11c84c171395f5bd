# Sensor model tests (world/sensors): RNG, statistics, rates, vision gating,
# magnetometer, encoders, faults, bad input.
add_executable(test_sensors ${CMAKE_CURRENT_LIST_DIR}/test_sensors.c)
target_include_directories(test_sensors PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_sensors PRIVATE sd_world)

# One ctest per case (sd_test.h), each with a timeout.  `digest_print` is a
# helper that determinism_processes runs as a child process, not a test.
set(_sens_cases
  rng_reference
  rng_gauss
  determinism
  determinism_processes
  gnss_stats
  gyro_stats
  gyro_bias_walk
  star_stats
  rates
  time_errors
  vision_range
  vision_cone
  vision_sigma_law
  vision_max_targets
  mag_rotation
  encoders_latches
  fault_bias
  fault_noise
  fault_stuck
  fault_dropout
  fault_errors
  bad_params
  bad_truth
  reset_repeats)
foreach(_case IN LISTS _sens_cases)
  add_test(NAME sens.${_case} COMMAND test_sensors ${_case})
  set_tests_properties(sens.${_case} PROPERTIES TIMEOUT 60)
endforeach()
