# conformance/: the conformance runner and the stream generator (see conformance/README.md).
file(GLOB CONF_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${CONF_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE bonestream_tools)
endforeach()
