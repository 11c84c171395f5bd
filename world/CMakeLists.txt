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

add_executable(swarmdock-world main.c)
target_link_libraries(swarmdock-world PRIVATE sd_dds sd_scenario sd_world sd_magnet sd_sensors)
