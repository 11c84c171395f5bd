# `swarmdock diff` (orchestrator/diff.h) on synthetic run directories.
add_executable(test_diff test_diff.c)
target_include_directories(test_diff PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_diff PRIVATE sd_orch)
sd_register_cases(test_diff diff TIMEOUT 30)
