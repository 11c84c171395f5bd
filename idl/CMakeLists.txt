# The wire contract: IDL types (one library every process links) and the
# one module that names the topics and sets their QoS.
idlc_generate(TARGET sd_idl FILES swarm.idl WARNINGS no-implicit-extensibility)

add_library(sd_dds STATIC sd_dds.c)
target_include_directories(sd_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_dds PUBLIC sd_idl CycloneDDS::ddsc)

# Which build this is (sd_build.h): the git facts are generated at every
# build, the rest are the top CMakeLists.txt's SD_BUILD_DEFINITIONS.
set(_git_c ${CMAKE_CURRENT_BINARY_DIR}/sd_build_git.c)
add_custom_target(sd_build_git
  COMMAND ${CMAKE_COMMAND} -D SRC=${CMAKE_SOURCE_DIR} -D OUT=${_git_c} -D COMMIT=${SD_GIT_COMMIT}
          -P ${CMAKE_SOURCE_DIR}/cmake/sd_git.cmake
  BYPRODUCTS ${_git_c}
  COMMENT "Reading the git commit"
  VERBATIM)
add_library(sd_build STATIC sd_build.c ${_git_c})
add_dependencies(sd_build sd_build_git)
target_include_directories(sd_build PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sd_build PRIVATE ${SD_BUILD_DEFINITIONS})
target_link_libraries(sd_build PUBLIC sd_idl)
