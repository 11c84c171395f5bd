# EHS geometry and joint control tests (agents/gnc/ehs_geom, ehs_ctrl, ehs_mpc).
# ehs_mpc.h is private to sd_gnc; the tests read it from agents/gnc.
add_executable(test_ehs ${CMAKE_CURRENT_LIST_DIR}/test_ehs.c)
target_include_directories(test_ehs PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/agents/gnc)
# sd_magnet: the compliant mode's gains are checked against the magnets' pull.
target_link_libraries(test_ehs PRIVATE sd_ehs_ctrl sd_magnet)

# One ctest per case (sd_test.h), each with a timeout.
set(_ehs_cases
  geom_eq1
  geom_inverse
  geom_jacobian
  geom_jacobian_fd
  geom_reach
  geom_folded_fits_box
  geom_virtual_work
  geom_mass
  ctrl_model_mass_inertia
  ctrl_ref_eval
  ctrl_limits
  ctrl_errors
  ctrl_deploy_pid
  ctrl_deploy_gain_scheduled
  ctrl_deploy_mpc
  ctrl_deploy_mpc_extrapolated
  controller_comparison
  mpc_qp_exhaustive
  mpc_constraints_active
  comp_preload_jacobian
  comp_damping_stiffness
  comp_limits
  comp_anchor_errors
  comp_closed_loop
  comp_magnet_dominates
  comp_magnet_capture)
foreach(_case IN LISTS _ehs_cases)
  add_test(NAME ehs.${_case} COMMAND test_ehs ${_case})
  set_tests_properties(ehs.${_case} PROPERTIES TIMEOUT 60)
endforeach()
