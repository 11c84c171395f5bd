# Formation planner tests (model/formation): optimal assignment
# against brute force, hexagon and honeycomb slot geometry and EHS port
# pairing, docking order, completion, load-time refusals.  Pure C, no DDS.
add_executable(test_formation ${CMAKE_CURRENT_LIST_DIR}/test_formation.c)
target_include_directories(test_formation PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_formation PRIVATE sd_formation sd_math sd_vehicle sd_orbit m)

sd_register_cases(test_formation formation TIMEOUT 30)
