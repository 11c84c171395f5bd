# The wire contract: IDL types (one library every process links) and the
# one module that names the topics and sets their QoS.
idlc_generate(TARGET sd_idl FILES swarm.idl WARNINGS no-implicit-extensibility)

add_library(sd_dds STATIC sd_dds.c)
target_include_directories(sd_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sd_dds PUBLIC sd_idl CycloneDDS::ddsc)
