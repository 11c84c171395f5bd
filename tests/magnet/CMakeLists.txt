# Magnetic end effectors (model/magnet/magnet.h): one ctest per case, plus the bench
# run once at a tiny size to prove it runs (no timing is asserted).
add_executable(test_magnet test_magnet.c)
target_include_directories(test_magnet PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_magnet PRIVATE sd_magnet)

sd_register_cases(test_magnet mag TIMEOUT 60)

# Cost per mag_step for 6, 24 and 96 cubesats (deploy/bench.sh may run it).
add_executable(bench_magnet bench_magnet.c)
target_link_libraries(bench_magnet PRIVATE sd_magnet)
add_test(NAME mag.bench_runs COMMAND bench_magnet --quick)
set_tests_properties(mag.bench_runs PROPERTIES TIMEOUT 60)
