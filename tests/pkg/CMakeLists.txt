# Packaging and provenance: the build identity and the scenario's SHA-256
# (test_build), `cmake --install` with the man pages and the shipped
# scenarios found by name (install.sh), the Debian package's installed
# binaries reproducing the golden digests (deb.sh).
add_executable(test_build test_build.c)
target_include_directories(test_build PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(test_build PRIVATE SD_TEST_PROJECT_VERSION="${PROJECT_VERSION}")
target_link_libraries(test_build PRIVATE sd_orch sd_build)
sd_register_cases(test_build pkg TIMEOUT 30)

# The shell cases: each its own DDS domain (80, 81), one at a time with
# each other (both install from this build directory).
set(_env "BIN=${CMAKE_BINARY_DIR}/bin;BUILD=${CMAKE_BINARY_DIR};SRC=${CMAKE_SOURCE_DIR}")
add_test(NAME pkg.install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install.sh)
set_tests_properties(pkg.install PROPERTIES TIMEOUT 180 ENVIRONMENT "${_env};DOMAIN=80" RESOURCE_LOCK sd_install)
add_test(NAME pkg.deb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deb.sh)
set_tests_properties(pkg.deb PROPERTIES TIMEOUT 300 ENVIRONMENT "${_env};DOMAIN=81" RESOURCE_LOCK sd_install)
