# transport/: live fan-out of BBA streams through existing servers (MQTT brokers). Depends on
# the codec and Debian's libmosquitto; codec/ itself stays standard-library only.
# Optional: without libmosquitto the module, bba_live and bba_recv are left out (a message says
# so) and the rest of the project builds as before.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(MOSQUITTO IMPORTED_TARGET libmosquitto)
endif()
if(NOT MOSQUITTO_FOUND)
  message(STATUS "transport: libmosquitto not found (Debian libmosquitto-dev): bba_live, bba_recv and their tests are not built")
  return()
endif()
file(GLOB TRANSPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bonestream_transport STATIC ${TRANSPORT_SOURCES})
target_include_directories(bonestream_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bonestream_transport PUBLIC bonestream::codec PRIVATE PkgConfig::MOSQUITTO)
add_library(bonestream::transport ALIAS bonestream_transport)
