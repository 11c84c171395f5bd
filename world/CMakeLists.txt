# The actuator models (thrusters and wheels, the EHS drives): pure C, no
# Bullet, so their tests link this alone.
add_library(sd_act STATIC
  act.c
  ehs_act.c)
target_include_directories(sd_act PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_act PUBLIC sd_vehicle PRIVATE sd_math m)

# Physics (the Bullet adapter) with the actuator models: no DDS here.
# phys.cpp holds the entry points of phys.h; the others are its mechanisms
# over the private phys_impl.h.
add_library(sd_world STATIC
  phys.cpp
  phys_build.cpp
  phys_load.cpp
  phys_momentum.cpp
  phys_freeze.cpp
  phys_contact.cpp
  dock.c)
target_include_directories(sd_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_world PUBLIC sd_act PkgConfig::BULLET sd_orbit sd_vehicle sd_math m)

# The world process's modules: the build from the scenario, the roster of
# agents, the tick's physics (plant) and end effectors, what is told
# (sample), their events.  No DDS here: tests/world drives them.
add_library(sd_world_proc STATIC
  build.c
  roster.c
  plant.c
  effect.c
  sample.c
  fapply.c
  wev.c
  wfault.c
  wreplan.c
  wring.c)
target_include_directories(sd_world_proc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_world_proc PUBLIC sd_world sd_scenario sd_magnet sd_sensors sd_vehicle
  sd_orbit sd_math m)

# The process: DDS to and from the modules (main.c), through one codec.
add_executable(swarmdock-world main.c wcodec.c)
target_link_libraries(swarmdock-world PRIVATE sd_dds sd_build sd_world_proc)
