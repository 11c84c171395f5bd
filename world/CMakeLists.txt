# Physics (the Bullet adapter) and the actuator models: no DDS here.
add_library(sd_world STATIC
  phys.cpp
  act.c
  ehs_act.c
  dock.c)
target_include_directories(sd_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_world PUBLIC PkgConfig::BULLET sd_orbit sd_vehicle sd_math m)

# The world process's modules: the build from the scenario, the roster of
# agents, the tick's physics (plant) and end effectors, what is told
# (sample), their events.  No DDS here: tests/world drives them.
add_library(sd_world_proc STATIC
  build.c
  roster.c
  plant.c
  effect.c
  sample.c
  wev.c)
target_include_directories(sd_world_proc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_world_proc PUBLIC sd_world sd_scenario sd_magnet sd_sensors sd_vehicle
  sd_orbit sd_math m)

# The process: DDS to and from the modules (main.c), through one codec.
add_executable(swarmdock-world main.c codec.c)
target_link_libraries(swarmdock-world PRIVATE sd_dds sd_world_proc)
