# The end-effector magnets (pure C): the world's physics and the agents'
# coil commands (the cancel current) share it.
add_library(sd_magnet STATIC magnet.c)
target_include_directories(sd_magnet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_magnet PUBLIC m)

# The reference orbit (pure C): the world's field and frames, the
# orchestrator's formation planner (CW transfer delta-v).
add_library(sd_orbit STATIC orbit.c)
target_include_directories(sd_orbit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_orbit PUBLIC m)

# The sensor models (pure C): the world samples them, the scenario parser
# checks the `sensors:` key against them.
add_library(sd_sensors STATIC sensors.c)
target_include_directories(sd_sensors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_sensors PUBLIC sd_gnc m)

# Physics and actuator models: no DDS here (STYLE.md).
add_library(sd_world STATIC
  phys.cpp
  act.c
  ehs_act.c
  dock.c)
target_include_directories(sd_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_world PUBLIC PkgConfig::BULLET sd_gnc sd_magnet sd_orbit sd_sensors m)

add_executable(swarmdock-world main.c)
target_link_libraries(swarmdock-world PRIVATE sd_dds sd_scenario sd_world)
