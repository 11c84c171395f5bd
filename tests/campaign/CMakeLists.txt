# `swarmdock campaign` (orchestrator/campaign.h): its parts without processes,
# one ctest per case; and small real campaigns (campaign.sh), each on its
# own DDS domain.
add_executable(test_campaign test_campaign.c)
target_include_directories(test_campaign PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_campaign PRIVATE sd_orch sd_scenario m)
sd_register_cases(test_campaign campaign TIMEOUT 30)

set(_sh ${CMAKE_CURRENT_SOURCE_DIR}/campaign.sh)
set(_env "BIN=${CMAKE_BINARY_DIR}/bin;SCENARIOS=${CMAKE_SOURCE_DIR}/orchestrator/scenarios;CAMPAIGNS=${CMAKE_SOURCE_DIR}/orchestrator/campaigns")
add_test(NAME campaign.small COMMAND ${_sh} small)
set_tests_properties(campaign.small PROPERTIES TIMEOUT 240 ENVIRONMENT "${_env};DOMAIN=61")
add_test(NAME campaign.interrupt COMMAND ${_sh} interrupt)
set_tests_properties(campaign.interrupt PROPERTIES TIMEOUT 120 ENVIRONMENT "${_env};DOMAIN=62")
add_test(NAME campaign.shipped_files COMMAND ${_sh} shipped)
set_tests_properties(campaign.shipped_files PROPERTIES TIMEOUT 120 ENVIRONMENT "${_env};DOMAIN=63")
