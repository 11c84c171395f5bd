add_executable(swarmdock
  main.c
  assembly.c
  record.c
  report.c)
target_link_libraries(swarmdock PRIVATE sd_dds sd_scenario sd_formation sd_orbit sd_math)
