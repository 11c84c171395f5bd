# GNC algorithms: no DDS here (STYLE.md).
add_library(sd_gnc STATIC
  gnc/att.c
  gnc/traj.c
  gnc/pid.c
  gnc/ctrl.c)
target_include_directories(sd_gnc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gnc)
target_link_libraries(sd_gnc PUBLIC m)

add_library(sd_nav STATIC nav/nav.c)
target_include_directories(sd_nav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/nav)
target_link_libraries(sd_nav PUBLIC sd_gnc)

add_executable(swarmdock-agent main.c)
target_link_libraries(swarmdock-agent PRIVATE sd_dds sd_scenario sd_gnc sd_nav)
