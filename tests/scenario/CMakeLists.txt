# Scenario parser and cubesat mass properties (orchestrator/scenario.c,
# orchestrator/vehicle.c).
add_executable(test_scenario test_scenario.c)
# sd_magnet: the coil constants scenario.h mirrors are checked against magnet.h.
target_link_libraries(test_scenario PRIVATE sd_scenario sd_magnet)
target_include_directories(test_scenario PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(test_scenario PRIVATE
  SCN_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/orchestrator/scenarios"
  SCN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

set(_scenario_cases
  full_scenario
  defaults
  ehs_tasks
  dock_tasks
  formation_keys
  role_tasks
  coil_constants
  round_trip
  paper_trajectory
  paper_ehs_deploy
  errors_schema
  errors_yaml
  errors_file
  robust
  mass_bus_only
  ehs_box_centres
  mass_one_ehs
  mass_four_ehs)
foreach(_case IN LISTS _scenario_cases)
  add_test(NAME scenario.${_case} COMMAND test_scenario ${_case})
  set_tests_properties(scenario.${_case} PROPERTIES
    TIMEOUT 30
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
