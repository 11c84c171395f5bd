cmake_minimum_required(VERSION 3.22)
project(swarmdock VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WERROR "Treat warnings as errors" OFF)
option(SANITIZE_ADDRESS "Build with AddressSanitizer" OFF)
option(SANITIZE_UNDEFINED "Build with UndefinedBehaviorSanitizer" OFF)
option(SANITIZE_THREAD "Build with ThreadSanitizer" OFF)

# One build gives bit-identical results on any x86-64 host: no fast-math,
# no -march=native, no FMA contraction (docs/physics.md, "Determinism").
add_compile_options(-ffp-contract=off -fno-fast-math)
# POSIX 2008 (clock_gettime, strdup, posix_spawn) on top of strict C11.
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
add_compile_options(-Wall -Wextra -Wshadow)
add_compile_options($<$<COMPILE_LANGUAGE:C>:-Wconversion> $<$<COMPILE_LANGUAGE:C>:-Wno-sign-conversion>)
if(WERROR)
  add_compile_options(-Werror)
endif()
set(_san "")
set(_sanl "")
if(SANITIZE_ADDRESS)
  list(APPEND _san address)
endif()
if(SANITIZE_UNDEFINED)
  list(APPEND _san undefined)
endif()
if(SANITIZE_THREAD)
  list(APPEND _san thread)
endif()
if(_san)
  list(JOIN _san "," _sanl)
  add_compile_options(-fsanitize=${_sanl} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${_sanl})
endif()
# The libFuzzer targets (tests/fuzz, docs/testing.md "Fuzzing"): a clang
# build of their own (deploy/fuzz.sh), every library instrumented for
# coverage with ASan and UBSan; only the fuzz targets are built from it.
option(SD_FUZZ "Build the libFuzzer targets (needs clang and its fuzzer runtime)" OFF)
if(SD_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SD_FUZZ needs clang (-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(CycloneDDS REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)
find_library(MATH_LIB m)

# What this build is made of, for the build-info module (idl/sd_build.h):
# every binary's --version, the identity checked at the join, summary.json's
# build block.  The git commit is read at every build (cmake/sd_git.cmake);
# a packager building from a tarball without .git may give it with
# -DSD_GIT_COMMIT=<hash>.
set(SD_GIT_COMMIT "" CACHE STRING "The git commit of a source tree without .git (default: read from git)")
set(_sd_compiler "${CMAKE_C_COMPILER_ID}-${CMAKE_C_COMPILER_VERSION}")
# The compile flags beyond this file's fixed ones (a user's CMAKE_C_FLAGS,
# e.g. -march=native, changes the digests): their text, and 12 hex digits
# of its SHA-256 in the identity.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _sd_bt)
set(_sd_flags_text "C: ${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_${_sd_bt}} | C++: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_sd_bt}} | sanitize: ${_sanl} | fuzz: ${SD_FUZZ}")
string(REGEX REPLACE "  +" " " _sd_flags_text "${_sd_flags_text}")
string(REPLACE "\"" "'" _sd_flags_text "${_sd_flags_text}")
string(REPLACE ";" "," _sd_flags_text "${_sd_flags_text}")
string(SHA256 _sd_flags "${_sd_flags_text}")
string(SUBSTRING "${_sd_flags}" 0 12 _sd_flags)
if(NOT "${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}" STREQUAL _sd_compiler)
  string(APPEND _sd_compiler "/${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}")
endif()
if("${BULLET_CFLAGS_OTHER}" MATCHES "BT_USE_DOUBLE_PRECISION")
  set(_sd_bullet_precision double)
else()
  set(_sd_bullet_precision single)
endif()
set(SD_BUILD_DEFINITIONS
  SD_BUILD_VERSION_STR="${PROJECT_VERSION}"
  SD_BUILD_TYPE_STR="${CMAKE_BUILD_TYPE}"
  SD_BUILD_COMPILER_STR="${_sd_compiler}"
  SD_BUILD_FLAGS_STR="${_sd_flags}"
  SD_BUILD_FLAGS_TEXT_STR="${_sd_flags_text}"
  SD_BUILD_CYCLONEDDS_STR="${CycloneDDS_VERSION}"
  SD_BUILD_BULLET_STR="${BULLET_VERSION}"
  SD_BUILD_BULLET_PRECISION_STR="${_sd_bullet_precision}"
  SD_BUILD_EIGEN_STR="${Eigen3_VERSION}"
  SD_BUILD_OCTOMAP_STR="${octomap_VERSION}"
  SD_BUILD_LIBYAML_STR="${YAML_VERSION}")

# All executables side by side: `swarmdock` finds its world and agents there.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The shipped scenarios and campaigns are found from the executable, at
# SD_SHARE_REL beside its bin/ (orchestrator/share.h): in an installation
# P/share/swarmdock, in the build tree build/share/swarmdock, whose folders
# link to the sources'.
include(GNUInstallDirs)
file(RELATIVE_PATH SD_SHARE_REL /p/${CMAKE_INSTALL_BINDIR} /p/${CMAKE_INSTALL_DATADIR}/swarmdock)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/swarmdock)
foreach(_d scenarios campaigns)
  if(NOT EXISTS ${CMAKE_BINARY_DIR}/share/swarmdock/${_d})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/orchestrator/${_d} ${CMAKE_BINARY_DIR}/share/swarmdock/${_d} SYMBOLIC)
  endif()
endforeach()

enable_testing()

# Dependency order: the shared models, the wire contract, then the processes.
add_subdirectory(model)
add_subdirectory(idl)
add_subdirectory(world)
add_subdirectory(agents)
add_subdirectory(orchestrator)
add_subdirectory(tests)

# ---- installation (docs/install.md) ----------------------------------------
# cmake --install build [--prefix P]: the three binaries side by side in
# P/bin (swarmdock finds the others beside itself), the shipped scenarios and
# campaigns in P/share/swarmdock/, the docs in P/share/doc/swarmdock/, the
# man pages made from each binary's --help.
install(TARGETS swarmdock swarmdock-world swarmdock-agent RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY orchestrator/scenarios orchestrator/campaigns DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmdock
        FILES_MATCHING PATTERN "*.yaml")
install(FILES README.md CHANGELOG.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
set(_man ${CMAKE_BINARY_DIR}/man)
set(_mans "")
foreach(_p swarmdock swarmdock-world swarmdock-agent)
  set(_others swarmdock swarmdock-world swarmdock-agent)
  list(REMOVE_ITEM _others ${_p})
  if(_p STREQUAL swarmdock)
    set(_sum "run, check, compare and campaign swarmdock scenarios (the orchestrator)")
  elseif(_p STREQUAL swarmdock-world)
    set(_sum "the swarmdock world process: owns truth, steps the physics in lockstep")
  else()
    set(_sum "the flight software of one swarmdock cubesat")
  endif()
  add_custom_command(OUTPUT ${_man}/${_p}.1
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_man}
    COMMAND ${CMAKE_COMMAND} -D PROG=$<TARGET_FILE:${_p}> -D NAME=${_p} -D "SUMMARY=${_sum}"
            -D "SEE_ALSO=${_others}" -D OUT=${_man}/${_p}.1
            -P ${CMAKE_SOURCE_DIR}/cmake/sd_man.cmake
    DEPENDS ${_p} ${CMAKE_SOURCE_DIR}/cmake/sd_man.cmake
    COMMENT "Man page ${_p}.1 from ${_p} --help"
    VERBATIM)
  list(APPEND _mans ${_man}/${_p}.1)
endforeach()
add_custom_target(man ALL DEPENDS ${_mans})
install(FILES ${_mans} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)


# ---- the Debian package (deploy/package.sh) ------------------------------------
# cpack -G DEB in the build directory: swarmdock_<version>_amd64.deb, what
# `cmake --install` installs under /usr, its library dependencies declared
# from the binaries (dpkg-shlibdeps: libddsc0, Bullet's, OctoMap's, libyaml,
# libstdc++), none bundled.
set(CPACK_PACKAGE_NAME swarmdock)
set(CPACK_PACKAGE_VENDOR swarmdock)
set(CPACK_PACKAGE_CONTACT "swarmdock maintainers <swarmdock@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "distributed simulator of CubeSat swarms that dock with extensible hook systems")
set(CPACK_PACKAGE_DESCRIPTION "Every cubesat is its own process; a world process integrates the
multibody system in Bullet; an orchestrator runs a scenario, records it
and reports.  The processes talk over Cyclone DDS in lockstep: the same
scenario, seed and build give the same result bit for bit.")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# the figures of every run (plots/*.png) are drawn by gnuplot, a program, not a library
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox | gnuplot")
include(CPack)
