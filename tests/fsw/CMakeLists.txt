# The agent's flight software (agents/fsw/fsw.h) on scripted inputs, and
# the agent's codec (agents/codec.h): no DDS traffic.
add_executable(test_fsw ${CMAKE_CURRENT_LIST_DIR}/test_fsw.c)
target_include_directories(test_fsw PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_fsw PRIVATE sd_fsw m)
sd_register_cases(test_fsw fsw TIMEOUT 60)

add_executable(test_codec ${CMAKE_CURRENT_LIST_DIR}/test_codec.c)
target_include_directories(test_codec PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_codec PRIVATE sd_agent_codec m)
sd_register_cases(test_codec codec TIMEOUT 30)
