# Benchmark programs (deploy/bench.sh runs them; they are not tests).
add_executable(bench_roundtrip bench_roundtrip.c)
target_link_libraries(bench_roundtrip PRIVATE sd_dds)

# Cost per phys_step for 1, 6 and 24 bodies.
add_executable(bench_phys bench_phys.c)
target_link_libraries(bench_phys PRIVATE sd_world)

# The same bodies stepped by a bare Bullet loop (compiles phys.cpp in), for
# the world-versus-bare ratio.
add_executable(bench_bare bench_bare.cpp)
target_include_directories(bench_bare PRIVATE ${CMAKE_SOURCE_DIR}/world)
target_link_libraries(bench_bare PRIVATE PkgConfig::BULLET sd_vehicle sd_orbit sd_math)
