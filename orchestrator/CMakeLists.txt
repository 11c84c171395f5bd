# The orchestrator's modules (no DDS participant of their own: the unit
# tests in tests/orchestrator link them without a network), and the
# executable that wires them to DDS.
add_library(sd_orch STATIC
  assembly.c
  campaign.c
  campaign_run.c
  campaign_tab.c
  jsonr.c
  diff.c
  ocodec.c
  ofault.c
  procs.c
  progress.c
  record.c
  report.c
  rundir.c
  sha256.c
  share.c)
target_include_directories(sd_orch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_source_files_properties(share.c PROPERTIES COMPILE_DEFINITIONS SHARE_REL_DIR="${SD_SHARE_REL}")
target_link_libraries(sd_orch PUBLIC sd_idl sd_build sd_scenario sd_formation sd_orbit sd_math PRIVATE sd_sensors PkgConfig::YAML m)

add_executable(swarmdock main.c campaign_cmd.c)
target_link_libraries(swarmdock PRIVATE sd_orch sd_dds)
