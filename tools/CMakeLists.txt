# tools/: the command-line programs. tools/lib/*.cpp holds the jobs they share; every
# tools/*.cpp is one program named after its file.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB TOOLS_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp)
add_library(bonestream_tools STATIC ${TOOLS_LIB_SOURCES})
target_include_directories(bonestream_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lib)
target_link_libraries(bonestream_tools PUBLIC bonestream::scene bonestream::codec
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(bonestream_tools PRIVATE BONESTREAM_VERSION="${PROJECT_VERSION}")
file(GLOB TOOL_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# `cmake --build build --target tools` (make tools / make demo): the libraries and the
# programs only, no tests or benchmarks.
add_custom_target(tools)
# The live tools need the transport module (libmosquitto); without it they are left out.
set(TRANSPORT_TOOLS bba_live bba_recv)
foreach(src ${TOOL_MAINS})
  get_filename_component(name ${src} NAME_WE)
  if(name IN_LIST TRANSPORT_TOOLS AND NOT TARGET bonestream_transport)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE bonestream_tools)
  if(name IN_LIST TRANSPORT_TOOLS)
    target_link_libraries(${name} PRIVATE bonestream_transport)
  endif()
  if(name STREQUAL "bba_decode" AND TARGET bonestream_transport)  # http(s):// input (libcurl)
    target_link_libraries(${name} PRIVATE bonestream_transport)
  endif()
  add_dependencies(tools ${name})
endforeach()
