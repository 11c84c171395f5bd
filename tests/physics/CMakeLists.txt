# Physics and actuator tests, one ctest per case (prefix physics.).
# The actuator models (world/act.h, world/ehs_act.h) without Bullet: sd_act
# alone.
add_executable(test_act test_act.c)
target_include_directories(test_act PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_act PRIVATE sd_act)
sd_register_cases(test_act physics TIMEOUT 60)

# The Bullet adapter (world/phys.h): rigid bodies, EHS links, freezing,
# latches and contacts; phys_fixture.h builds their cubesats.
foreach(t body ehs freeze contact)
  add_executable(test_phys_${t} test_phys_${t}.c)
  target_include_directories(test_phys_${t} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(test_phys_${t} PRIVATE sd_world)
  sd_register_cases(test_phys_${t} physics TIMEOUT 60)
endforeach()
# scn_vehicle_defaults (Table I) for veh_mass_properties, the uniform-box
# reference of ehs_folded_is_rigid.
target_link_libraries(test_phys_ehs PRIVATE sd_scenario)
