# The orchestrator's modules without DDS (orchestrator/): the verdict and
# exit-code rules, the summary's nav block and nav.png's data (report.h),
# the progress display (progress.h) and the scenario -> wire encoding
# (ocodec.h), on scripted recorder contents.
add_executable(test_orchestrator test_orchestrator.c)
target_include_directories(test_orchestrator PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_orchestrator PRIVATE sd_orch)
sd_register_cases(test_orchestrator orchestrator TIMEOUT 30)

# The orchestrator's side of faults (ofault.h, and what record.h and
# report.h write of them), on scripted recorder contents and, for the
# signals, real child processes.
add_executable(test_ofault test_ofault.c)
target_include_directories(test_ofault PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_ofault PRIVATE sd_orch)
sd_register_cases(test_ofault orchestrator TIMEOUT 30)
