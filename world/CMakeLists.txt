# Physics and actuator models: no DDS here (STYLE.md).
add_library(sd_world STATIC
  phys.cpp
  act.c
  ehs_act.c
  magnet.c
  orbit.c
  sensors.c)
target_include_directories(sd_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_world PUBLIC PkgConfig::BULLET sd_gnc m)

add_executable(swarmdock-world main.c)
target_link_libraries(swarmdock-world PRIVATE sd_dds sd_scenario sd_world)
