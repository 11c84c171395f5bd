# The agent's GNC algorithms: no DDS here.
add_library(sd_gnc STATIC
  gnc/traj.c
  gnc/pid.c
  gnc/ctrl.c
  gnc/tasks.c
  gnc/guid.c
  gnc/formest.c
  gnc/porthealth.c)
target_include_directories(sd_gnc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gnc)
target_link_libraries(sd_gnc PUBLIC sd_math sd_vehicle m)

# EHS joint control; its MPC is a C++/Eigen adapter (gnc/ehs_mpc.h).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(sd_ehs_ctrl STATIC
  gnc/ehs_ctrl.c
  gnc/ehs_mpc.cpp)
target_link_libraries(sd_ehs_ctrl PUBLIC sd_gnc PRIVATE Eigen3::Eigen)

# Navigation: truth pass-through (nav.c) and the error-state EKF, a
# C++/Eigen adapter behind a C header (nav/ekf.h).
add_library(sd_nav STATIC nav/nav.c nav/fdi.c nav/afd.c nav/ekf.cpp)
target_include_directories(sd_nav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/nav)
target_link_libraries(sd_nav PUBLIC sd_gnc PRIVATE Eigen3::Eigen)

# The flight software (fsw/fsw.h): the agent's modules composed per tick,
# on plain structs, no DDS.
add_library(sd_fsw STATIC fsw/fsw.c fsw/fsw_link.c fsw/fsw_role.c)
target_include_directories(sd_fsw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fsw)
target_link_libraries(sd_fsw PUBLIC sd_gnc sd_ehs_ctrl sd_nav sd_transit sd_scenario sd_magnet sd_orbit sd_sensors
  sd_vehicle sd_math)

# The agent's one codec (acodec.h): wire samples and codes <-> the modules.
add_library(sd_agent_codec STATIC acodec.c)
target_include_directories(sd_agent_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_agent_codec PUBLIC sd_fsw sd_idl)

add_executable(swarmdock-agent main.c)
target_link_libraries(swarmdock-agent PRIVATE sd_dds sd_build sd_agent_codec sd_fsw)

# The multi-stage motion planner (FMM over an OctoMap grid, then SLQ
# unconstrained and constrained): C++ adapters behind gnc/planner.h.
find_package(octomap REQUIRED)
add_library(sd_planner STATIC
  gnc/planner.cpp
  gnc/planner_map.cpp
  gnc/planner_fmm.cpp
  gnc/planner_slq.cpp)
target_include_directories(sd_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gnc ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(sd_planner PUBLIC sd_gnc PRIVATE sd_orbit Eigen3::Eigen ${OCTOMAP_LIBRARIES})

# Planner-flown transits (gnc/transit.h): the planner's plans as the bus
# controller's reference, replanned when the map of the swarm changes.
add_library(sd_transit STATIC gnc/transit.c)
target_link_libraries(sd_transit PUBLIC sd_planner sd_gnc PRIVATE sd_orbit)
