# Docking decisions (world/dock.h) with the magnets (world/magnet.h).
add_executable(test_dock test_dock.c)
target_include_directories(test_dock PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_dock PRIVATE sd_world)
foreach(_c capture_tolerances breakaway_and_release capture_contact_zone params_validate)
  add_test(NAME dock.${_c} COMMAND test_dock ${_c})
  set_tests_properties(dock.${_c} PROPERTIES TIMEOUT 30)
endforeach()
