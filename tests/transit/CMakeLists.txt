# Planner-flown transit tests (agents/gnc/transit.h).
add_executable(test_transit ${CMAKE_CURRENT_LIST_DIR}/test_transit.c)
target_include_directories(test_transit PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_transit PRIVATE sd_transit m)

sd_register_cases(test_transit transit TIMEOUT 60)
