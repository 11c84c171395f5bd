# Motion planner tests (agents/gnc/planner.h) and its bench.
add_executable(test_planner ${CMAKE_CURRENT_LIST_DIR}/test_planner.c)
target_include_directories(test_planner PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_planner PRIVATE sd_planner m)

sd_register_cases(test_planner planner TIMEOUT 60)

# The bench (warm three-stage vs cold stage 3 over seeded random swarms);
# run it by hand: bench_planner [--cases N] [--seed S].  The ctest is a
# smoke run of three cases.
add_executable(bench_planner ${CMAKE_CURRENT_LIST_DIR}/bench_planner.c)
target_link_libraries(bench_planner PRIVATE sd_planner m)
add_test(NAME planner.bench_smoke COMMAND bench_planner --cases 3)
set_tests_properties(planner.bench_smoke PROPERTIES TIMEOUT 60)
