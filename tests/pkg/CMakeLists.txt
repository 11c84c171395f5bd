# Packaging and provenance: the build identity and the scenario's SHA-256
# (test_build), `cmake --install` with the man pages and the shipped
# scenarios found by name (install.sh), the Debian package's installed
# binaries reproducing the golden digests (deb.sh).
add_executable(test_build test_build.c)
target_include_directories(test_build PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(test_build PRIVATE SD_TEST_PROJECT_VERSION="${PROJECT_VERSION}")
target_link_libraries(test_build PRIVATE sd_orch sd_build)
sd_register_cases(test_build pkg TIMEOUT 30)
