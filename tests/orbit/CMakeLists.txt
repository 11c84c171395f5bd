# Orbit module tests (model/orbit/orbit.h): CW dynamics, the forced CW
# propagation, frames, gravity-gradient torque, CW targeting.  Pure C.
add_executable(test_orbit ${CMAKE_CURRENT_LIST_DIR}/test_orbit.c)
target_include_directories(test_orbit PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_orbit PRIVATE sd_orbit m)

sd_register_cases(test_orbit orbit TIMEOUT 30)
