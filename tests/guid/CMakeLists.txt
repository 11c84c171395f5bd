# Formation guidance mode machine tests (agents/gnc/guid.h) on scripted inputs.
add_executable(test_guid ${CMAKE_CURRENT_LIST_DIR}/test_guid.c)
target_include_directories(test_guid PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_guid PRIVATE sd_gnc m)

sd_register_cases(test_guid guid TIMEOUT 30)
