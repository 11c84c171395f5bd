# The scenario parser is shared by every process (the Scenario topic carries
# the resolved YAML text).
add_library(sd_scenario STATIC
  scenario.c
  vehicle.c)
target_include_directories(sd_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# orbit.h for its altitude range (macros only; no world code is linked)
target_include_directories(sd_scenario PRIVATE ${CMAKE_SOURCE_DIR}/world)
target_link_libraries(sd_scenario PUBLIC PkgConfig::YAML sd_gnc m)

add_executable(swarmdock
  main.c
  record.c
  report.c)
target_link_libraries(swarmdock PRIVATE sd_dds sd_scenario sd_gnc)
