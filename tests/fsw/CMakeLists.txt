# The agent's flight software (agents/fsw/fsw.h) on scripted inputs, and
# the agent's codec (agents/acodec.h): no DDS traffic.
add_executable(test_fsw ${CMAKE_CURRENT_LIST_DIR}/test_fsw.c)
target_include_directories(test_fsw PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_fsw PRIVATE sd_fsw m)
sd_register_cases(test_fsw fsw TIMEOUT 60)

add_executable(test_acodec ${CMAKE_CURRENT_LIST_DIR}/test_acodec.c)
target_include_directories(test_acodec PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_acodec PRIVATE sd_agent_codec m)
sd_register_cases(test_acodec acodec TIMEOUT 30)
