# conformance/: the conformance runner and the stream generator (see conformance/README.md).
# Every conformance/*.cpp is a program, except generate_*_streams.cpp: those hold more cases
# of generate_streams and are compiled into it.
add_subdirectory(reference_fba)
file(GLOB CONF_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB CONF_CASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/generate_*_streams.cpp)
list(REMOVE_ITEM CONF_SOURCES ${CONF_CASE_SOURCES})
foreach(src ${CONF_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE bonestream_tools)
endforeach()
target_sources(generate_streams PRIVATE ${CONF_CASE_SOURCES})
target_link_libraries(generate_streams PRIVATE bonestream_reference_fba)
