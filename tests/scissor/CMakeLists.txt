# The 24-link scissor boom reference (scissor_ref) and its validation
# against paper eq. 1 and the practical boom model (world/phys.h).
add_executable(test_scissor test_scissor.c scissor_ref.cpp)
target_include_directories(test_scissor PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_scissor PRIVATE sd_world sd_vehicle PkgConfig::BULLET m)

sd_register_cases(test_scissor scissor TIMEOUT 300)
