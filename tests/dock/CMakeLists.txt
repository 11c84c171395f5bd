# Docking decisions (world/dock.h) with the magnets (model/magnet/magnet.h).
add_executable(test_dock test_dock.c)
target_include_directories(test_dock PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_dock PRIVATE sd_world sd_magnet)
sd_register_cases(test_dock dock TIMEOUT 30)
