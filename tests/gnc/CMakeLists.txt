# GNC and navigation unit / closed-loop tests (agents/gnc, agents/nav).
add_executable(test_gnc ${CMAKE_CURRENT_LIST_DIR}/test_gnc.c)
target_include_directories(test_gnc PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_gnc PRIVATE sd_gnc sd_nav)

# One ctest per case (sd_test.h), each with a timeout.
set(_gnc_cases
  att_euler_to_quat
  att_euler_roundtrip
  att_rotate_dcm
  att_rotvec_roundtrip
  att_error_angle_known
  traj_trapezoid
  traj_triangle
  traj_position
  traj_attitude
  pid_pure_p
  pid_integral
  pid_antiwindup
  pid_output_clamp
  ctrl_gains
  ctrl_limits
  ctrl_closed_loop_trapezoid
  ctrl_closed_loop_triangle
  ctrl_hold_disturbance
  ctrl_step_recovery
  ctrl_lvlh_rate
  ctrl_keep_cw
  nav_truth_passthrough
  nav_stale_rejected)
foreach(_case IN LISTS _gnc_cases)
  add_test(NAME gnc.${_case} COMMAND test_gnc ${_case})
  set_tests_properties(gnc.${_case} PROPERTIES TIMEOUT 30)
endforeach()

# The agent's task list (agents/gnc/tasks.h).
add_executable(test_tasks test_tasks.c)
target_include_directories(test_tasks PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_tasks PRIVATE sd_gnc)
foreach(_c gotos_chain goto_tolerance_and_supersede ehs_reference ehs_bad_port
           capture_done_on_latch capture_failed_on_timeout release_done_on_unlatch
           release_failed_on_timeout coil_commands init_refusals)
  add_test(NAME tasks.${_c} COMMAND test_tasks ${_c})
  set_tests_properties(tasks.${_c} PROPERTIES TIMEOUT 30)
endforeach()
