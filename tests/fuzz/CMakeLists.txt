# libFuzzer targets (docs/testing.md, "Fuzzing").  Two builds meet here:
#  - the clang build with SD_FUZZ=ON (deploy/fuzz.sh makes it in
#    build/fuzz): the targets themselves;
#  - the ordinary build: the smoke as ctest cases, when clang can link
#    libFuzzer: fuzz.build makes the clang build (a fixture), then
#    fuzz.scenario and fuzz.command replay tests/fuzz/regress/ and fuzz
#    for 20 s each.
if(SD_FUZZ)
  # The scenario parser on arbitrary bytes.
  add_executable(fuzz_scenario fuzz_scenario.c)
  target_link_libraries(fuzz_scenario PRIVATE sd_scenario)
  # A Command's fields through the world's codec, roster and actuators:
  # just those world sources (no Bullet, no DDS participant).
  add_executable(fuzz_command fuzz_command.c ${CMAKE_SOURCE_DIR}/world/roster.c
    ${CMAKE_SOURCE_DIR}/world/wev.c ${CMAKE_SOURCE_DIR}/world/wcodec.c)
  target_include_directories(fuzz_command PRIVATE ${CMAKE_SOURCE_DIR}/world)
  target_link_libraries(fuzz_command PRIVATE sd_act sd_idl sd_sensors sd_magnet sd_orbit sd_math m)
  foreach(_t fuzz_scenario fuzz_command)
    target_link_options(${_t} PRIVATE -fsanitize=fuzzer)
  endforeach()
  add_custom_target(fuzz_targets DEPENDS fuzz_scenario fuzz_command)
  return()
endif()

set(_fuzz_sh ${CMAKE_SOURCE_DIR}/deploy/fuzz.sh)
set(_fuzz_env "FUZZ_BUILD=${CMAKE_BINARY_DIR}/fuzz")
# Can clang link a libFuzzer program here (clang and its fuzzer runtime,
# libclang-rt-dev on Debian)?
find_program(SD_CLANG NAMES clang clang-14)
set(_fuzz_ok FALSE)
if(SD_CLANG)
  set(_probe ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.c)
  file(WRITE ${_probe} "#include <stddef.h>\n#include <stdint.h>\n"
       "int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n")
  execute_process(COMMAND ${SD_CLANG} -fsanitize=fuzzer,address,undefined ${_probe}
                          -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
                  RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
  if(_rc EQUAL 0)
    set(_fuzz_ok TRUE)
  endif()
endif()
if(_fuzz_ok)
  add_test(NAME fuzz.build COMMAND ${_fuzz_sh} --build)
  set_tests_properties(fuzz.build PROPERTIES TIMEOUT 900 FIXTURES_SETUP fuzz_build
    ENVIRONMENT "${_fuzz_env}")
  foreach(_t scenario command)
    add_test(NAME fuzz.${_t} COMMAND ${_fuzz_sh} --smoke ${_t})
    set_tests_properties(fuzz.${_t} PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED fuzz_build
      ENVIRONMENT "${_fuzz_env}")
  endforeach()
else()
  message(STATUS "fuzz: clang with libFuzzer not found: the fuzz smoke is skipped (deploy/setup.sh installs it)")
  add_test(NAME fuzz.NOT_AVAILABLE COMMAND sh -c
    "echo 'clang with libFuzzer not found: run deploy/setup.sh'; exit 77")
  set_tests_properties(fuzz.NOT_AVAILABLE PROPERTIES SKIP_RETURN_CODE 77)
endif()
