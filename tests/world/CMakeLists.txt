# The world process's modules without DDS (world/roster.h, effect.h,
# build.h): the roster on scripted sample sequences; the end effectors and
# the build against the physics (phys.h, dock.h, magnet.h, vehicle.h).
foreach(t roster effect build wfault wring wreplan fapply)
  add_executable(test_world_${t} test_${t}.c)
  target_include_directories(test_world_${t} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(test_world_${t} PRIVATE sd_world_proc)
  sd_register_cases(test_world_${t} world_${t} TIMEOUT 60)
endforeach()
# The world's codec, compiled in (it belongs to the process, not a library).
add_executable(test_world_wcodec test_wcodec.c ${CMAKE_SOURCE_DIR}/world/wcodec.c)
target_include_directories(test_world_wcodec PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_world_wcodec PRIVATE sd_world_proc sd_idl)
sd_register_cases(test_world_wcodec world_wcodec TIMEOUT 30)
