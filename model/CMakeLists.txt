# The shared models: pure C11 libraries that every process may use and that
# use nothing above them (no DDS, Bullet, OctoMap, Eigen, nor a header of a
# process folder or of idl/).  One library per folder, each folder its own
# include directory, in dependency order.  docs/architecture.md has the map.

# Quaternions, Euler angles, rotation vectors; 3-vectors.
add_library(sd_math STATIC math/att.c math/vec.c)
target_include_directories(sd_math PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/math)
target_link_libraries(sd_math PUBLIC m)

# One cubesat: paper Table I, eq. 1's scissor geometry, the port frames,
# the boxes' mass properties.
add_library(sd_vehicle STATIC vehicle/ehs_geom.c vehicle/vehicle.c)
target_include_directories(sd_vehicle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vehicle)
target_link_libraries(sd_vehicle PUBLIC m)

# The reference orbit: CW field, frames, gravity gradient, CW propagation.
add_library(sd_orbit STATIC orbit/orbit.c)
target_include_directories(sd_orbit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/orbit)
target_link_libraries(sd_orbit PUBLIC m PRIVATE sd_math)

# The end-effector magnets and their coils.
add_library(sd_magnet STATIC magnet/magnet.c)
target_include_directories(sd_magnet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/magnet)
target_link_libraries(sd_magnet PUBLIC m PRIVATE sd_math)

# The sensor models the world samples (GNSS, gyro, star tracker,
# magnetometer, LED-pattern vision).
add_library(sd_sensors STATIC sensors/sensors.c)
target_include_directories(sd_sensors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sensors)
target_link_libraries(sd_sensors PUBLIC m PRIVATE sd_math)

# The scenario format: types, the typed YAML reader, the sections, the
# emitter (every process parses the same resolved text).
add_library(sd_scenario STATIC scenario/scenario.c scenario/scn_tasks.c scenario/scn_faults.c
  scenario/scn_yaml.c scenario/scn_emit.c)
target_include_directories(sd_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/scenario)
target_link_libraries(sd_scenario PUBLIC sd_vehicle
  PRIVATE PkgConfig::YAML sd_orbit sd_sensors sd_magnet m)

# The formation planner: slots, assignment, port pairing, docking order,
# the seeded dispersal of the start positions.
add_library(sd_formation STATIC formation/formation.c formation/replan.c)
target_include_directories(sd_formation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/formation)
target_link_libraries(sd_formation PUBLIC m PRIVATE sd_math sd_vehicle sd_orbit)
