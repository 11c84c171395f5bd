# Magnetic end effectors (world/magnet.h): one ctest per case, plus the bench
# run once at a tiny size to prove it runs (no timing is asserted).
add_executable(test_magnet test_magnet.c)
target_include_directories(test_magnet PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_magnet PRIVATE sd_world)

set(_mag_cases
  closed_form_coaxial
  closed_form_side_by_side
  newton_angular_momentum
  energy_gradient
  coaxial_pull_known
  cap_continuous_bounded
  facing_tips_attract
  coil_step_response
  pairs_brute_force
  determinism
  bad_input)
foreach(_c IN LISTS _mag_cases)
  add_test(NAME mag.${_c} COMMAND test_magnet ${_c})
  set_tests_properties(mag.${_c} PROPERTIES TIMEOUT 60)
endforeach()

# Cost per mag_step for 6, 24 and 96 cubesats (deploy/bench.sh may run it).
add_executable(bench_magnet bench_magnet.c)
target_link_libraries(bench_magnet PRIVATE sd_world)
add_test(NAME mag.bench_runs COMMAND bench_magnet --quick)
set_tests_properties(mag.bench_runs PROPERTIES TIMEOUT 60)
