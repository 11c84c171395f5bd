# Multi-process tests: real world, agents and orchestrator processes on DDS.
# Each test gets its own DDS domain (and spawned runs their own discovery
# tag), so parallel ctest runs never see each other.
add_executable(test_agent test_agent.c)
target_link_libraries(test_agent PRIVATE sd_dds m)

find_program(JQ jq REQUIRED)
set(_cases one_agent six_agents digest_latency0 digest_latency1 agent_killed agent_rejoins
    nan_rejected malformed parallel_runs paper_trajectory interrupted realtime paper_ehs_deploy
    ehs_refused cw_free_drift dock_pair collision_fails hexagon_assembly
    formation_refused dock_pair_estimated honeycomb_24 agent_rejoins_link)
set(_domain 101)
foreach(_c IN LISTS _cases)
  add_test(NAME system.${_c} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/system.sh ${_c})
  set_tests_properties(system.${_c} PROPERTIES TIMEOUT 120
    ENVIRONMENT "BIN=${CMAKE_BINARY_DIR}/bin;DOMAIN=${_domain};SCENARIOS=${CMAKE_SOURCE_DIR}/orchestrator/scenarios")
  math(EXPR _domain "${_domain} + 1")
endforeach()
# The formation runs six cubesats for ~1000 s of sim time (~25 s alone on
# 2 cores; more when the machine is shared).
set_tests_properties(system.hexagon_assembly PROPERTIES TIMEOUT 400)
# 24 agent processes for ~1560 s of sim time (~2 min alone on 2 cores).
set_tests_properties(system.honeycomb_24 PROPERTIES TIMEOUT 900)
