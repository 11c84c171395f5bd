# Navigation EKF and tier selection tests (agents/nav/ekf.h).
add_executable(test_ekf ${CMAKE_CURRENT_LIST_DIR}/test_ekf.c)
target_include_directories(test_ekf PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_ekf PRIVATE sd_nav)

sd_register_cases(test_ekf nav TIMEOUT 60)

# Navigation module tests (agents/nav/nav.h): truth pass-through and the
# estimated mode against a simulated truth.
add_executable(test_nav ${CMAKE_CURRENT_LIST_DIR}/test_nav.c)
target_include_directories(test_nav PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_nav PRIVATE sd_nav)
sd_register_cases(test_nav nav TIMEOUT 60)

# Navigation fault detection (agents/nav/fdi.h) on scripted innovations.
add_executable(test_fdi ${CMAKE_CURRENT_LIST_DIR}/test_fdi.c)
target_include_directories(test_fdi PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_fdi PRIVATE sd_nav)
sd_register_cases(test_fdi nav TIMEOUT 30)

# Actuator fault detection (agents/nav/afd.h) on scripted commands and levels.
add_executable(test_afd ${CMAKE_CURRENT_LIST_DIR}/test_afd.c)
target_include_directories(test_afd PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_afd PRIVATE sd_nav)
sd_register_cases(test_afd nav TIMEOUT 30)
