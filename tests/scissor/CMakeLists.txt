# The 24-link scissor boom reference (scissor_ref) and its validation
# against paper eq. 1 and the practical boom model (world/phys.h).
add_executable(test_scissor test_scissor.c scissor_ref.cpp)
target_include_directories(test_scissor PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_scissor PRIVATE sd_world sd_gnc PkgConfig::BULLET m)

set(_scissor_cases
  ref_static_eq1
  practical_static
  slow_deployment_impulse)
foreach(_c IN LISTS _scissor_cases)
  add_test(NAME scissor.${_c} COMMAND test_scissor ${_c})
  set_tests_properties(scissor.${_c} PROPERTIES TIMEOUT 300)
endforeach()
