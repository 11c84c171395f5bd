# The scenario parser (model/scenario) and the cubesat mass properties
# (model/vehicle).
add_executable(test_scenario test_scenario.c)
# sd_magnet: the coil the current limits come from; sd_formation: the dispersal
# written into the resolved scenario; sd_sensors: the sensor names of faults.
target_link_libraries(test_scenario PRIVATE sd_scenario sd_magnet sd_formation sd_sensors)
target_include_directories(test_scenario PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(test_scenario PRIVATE
  SCN_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/orchestrator/scenarios"
  SCN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

sd_register_cases(test_scenario scenario TIMEOUT 30 PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

# The typed YAML reader on its own (model/scenario/scn__yaml.h, private to
# sd_scenario: the test includes it from the library's folder).
add_executable(test_scn_yaml test_scn_yaml.c)
target_link_libraries(test_scn_yaml PRIVATE sd_scenario PkgConfig::YAML)
target_include_directories(test_scn_yaml PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(test_scn_yaml PRIVATE SCN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
sd_register_cases(test_scn_yaml scenario TIMEOUT 30)
