# Benchmark programs (deploy/bench.sh runs them; they are not tests).
add_executable(bench_roundtrip bench_roundtrip.c)
target_link_libraries(bench_roundtrip PRIVATE sd_dds)

# Cost per phys_step for 1, 6 and 24 bodies.
add_executable(bench_phys bench_phys.c)
target_link_libraries(bench_phys PRIVATE sd_world)

# The same bodies stepped by a bare Bullet loop (the adapter's private
# phys_impl.h reaches its Bullet world), for the world-versus-bare ratio.
add_executable(bench_bare bench_bare.cpp)
target_link_libraries(bench_bare PRIVATE sd_world)
