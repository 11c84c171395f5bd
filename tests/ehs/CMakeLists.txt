# EHS geometry and joint control tests (model/vehicle/ehs_geom, agents/gnc/ehs_ctrl,
# ehs_mpc).  ehs_mpc.h is private to sd_ehs_ctrl; the tests read it from agents/gnc.
add_executable(test_ehs ${CMAKE_CURRENT_LIST_DIR}/test_ehs.c)
target_include_directories(test_ehs PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/agents/gnc)
# sd_magnet: the compliant mode's gains are checked against the magnets' pull.
target_link_libraries(test_ehs PRIVATE sd_ehs_ctrl sd_magnet)

sd_register_cases(test_ehs ehs TIMEOUT 60)
