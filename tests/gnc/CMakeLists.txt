# GNC and navigation unit / closed-loop tests (agents/gnc, agents/nav).
add_executable(test_gnc ${CMAKE_CURRENT_LIST_DIR}/test_gnc.c)
target_include_directories(test_gnc PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_gnc PRIVATE sd_gnc sd_nav)

sd_register_cases(test_gnc gnc TIMEOUT 30)

# The agent's task list (agents/gnc/tasks.h).
add_executable(test_tasks test_tasks.c)
target_include_directories(test_tasks PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_tasks PRIVATE sd_gnc)
sd_register_cases(test_tasks tasks TIMEOUT 30)

# The formation-relative estimate (agents/gnc/formest.h).
add_executable(test_formest test_formest.c)
target_include_directories(test_formest PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_formest PRIVATE sd_gnc m)
sd_register_cases(test_formest formest TIMEOUT 30)

# Port health: a dead or weak end effector from the capture's outcome and
# the magnetometer (agents/gnc/porthealth.h).
add_executable(test_porthealth test_porthealth.c)
target_include_directories(test_porthealth PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_porthealth PRIVATE sd_gnc m)
sd_register_cases(test_porthealth porthealth TIMEOUT 30)
