# The source layout (docs/architecture.md, "Module map"): who may include
# whom, read from every #include line; the self-test plants violations in
# a copy of the tree and checks each is reported.
add_test(NAME layout.includes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh ${CMAKE_SOURCE_DIR})
add_test(NAME layout.includes_detects COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh --self-test)
set_tests_properties(layout.includes layout.includes_detects PROPERTIES TIMEOUT 120)
# No two ctest cases share a name.
add_test(NAME layout.test_names_unique COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/unique_test_names.sh ${CMAKE_BINARY_DIR})
set_tests_properties(layout.test_names_unique PROPERTIES TIMEOUT 60)
