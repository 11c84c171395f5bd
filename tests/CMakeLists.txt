add_subdirectory(gnc)
add_subdirectory(scenario)
add_subdirectory(physics)
add_subdirectory(system)
