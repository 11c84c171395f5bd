# Physics and actuator tests (world/phys.h, world/act.h, world/ehs_act.h):
# one ctest per case.
add_executable(test_physics test_physics.c)
target_include_directories(test_physics PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_physics PRIVATE sd_world)
# scn_mass_properties: the uniform-box reference of ehs_folded_is_rigid.
target_link_libraries(test_physics PRIVATE sd_scenario)

sd_register_cases(test_physics physics TIMEOUT 60)
