# Sensor model tests (model/sensors): RNG, statistics, rates, vision gating,
# magnetometer, encoders, faults, bad input.
add_executable(test_sensors ${CMAKE_CURRENT_LIST_DIR}/test_sensors.c)
target_include_directories(test_sensors PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_sensors PRIVATE sd_sensors sd_math)

sd_register_cases(test_sensors sens TIMEOUT 60)
