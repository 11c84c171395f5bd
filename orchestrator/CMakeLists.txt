# The scenario parser is shared by every process (the Scenario topic carries
# the resolved YAML text).
add_library(sd_scenario STATIC
  scenario.c
  vehicle.c)
# The formation planner (slots, optimal assignment, port pairing, docking
# order); pure C, the CW transfer delta-v from world/orbit.h.
add_library(sd_formation STATIC formation.c)
target_include_directories(sd_formation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_formation PUBLIC sd_orbit sd_gnc m)
target_include_directories(sd_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# orbit.h for its altitude range (macros only; no world code is linked)
target_include_directories(sd_scenario PRIVATE ${CMAKE_SOURCE_DIR}/world)
target_link_libraries(sd_scenario PUBLIC PkgConfig::YAML sd_gnc sd_sensors m)

add_executable(swarmdock
  main.c
  assembly.c
  record.c
  report.c)
target_link_libraries(swarmdock PRIVATE sd_dds sd_scenario sd_formation sd_gnc)
