# Formation planner tests (model/formation): optimal assignment
# against brute force, hexagon and honeycomb slot geometry and EHS port
# pairing, docking order, completion, load-time refusals.  Pure C, no DDS.
add_executable(test_formation ${CMAKE_CURRENT_LIST_DIR}/test_formation.c)
target_include_directories(test_formation PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_formation PRIVATE sd_formation sd_math sd_vehicle sd_orbit m)

sd_register_cases(test_formation formation TIMEOUT 30)

# The re-planner (model/formation/replan.h): the spare of least delta-v, the
# largest connected part without a slot (the ring, honeycomb-24), an edge
# that cannot be made, a latched agent kept as passive mass, determinism.
add_executable(test_replan ${CMAKE_CURRENT_LIST_DIR}/test_replan.c)
target_include_directories(test_replan PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_replan PRIVATE sd_formation sd_math sd_vehicle sd_orbit m)

sd_register_cases(test_replan replan TIMEOUT 30)
