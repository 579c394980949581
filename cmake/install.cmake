# Install rules of the package: CMake config (find_package(bonestream) -> bonestream::decoder,
# bonestream::codec) and the pkg-config file `bonestream`. Libraries and headers are
# installed by codec/CMakeLists.txt. The prefix is the install-time one
# (cmake --install build --prefix P, or make install PREFIX=P): both files find the
# installation relative to where they are.
include(CMakePackageConfigHelpers)
set(BONESTREAM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/bonestream)

# A static libbonestream_decoder.a needs the C++ runtime when a C program links it.
if(BUILD_SHARED_LIBS)
  set(BONESTREAM_RUNTIME_LIBS "")
  set(BONESTREAM_PC_LIBS "")
  set(BONESTREAM_PC_LIBS_PRIVATE "-lstdc++ -lm")
else()
  set(BONESTREAM_RUNTIME_LIBS "stdc++;m")
  set(BONESTREAM_PC_LIBS "-lstdc++ -lm")
  set(BONESTREAM_PC_LIBS_PRIVATE "")
  target_link_libraries(bonestream_decoder INTERFACE $<INSTALL_INTERFACE:stdc++> $<INSTALL_INTERFACE:m>)
endif()

install(EXPORT bonestreamTargets NAMESPACE bonestream:: DESTINATION ${BONESTREAM_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/bonestreamConfig.cmake.in
  ${PROJECT_BINARY_DIR}/bonestreamConfig.cmake INSTALL_DESTINATION ${BONESTREAM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bonestreamConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bonestreamConfig.cmake ${PROJECT_BINARY_DIR}/bonestreamConfigVersion.cmake
  DESTINATION ${BONESTREAM_CMAKE_DIR})

file(RELATIVE_PATH BONESTREAM_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" BONESTREAM_PC_TO_PREFIX "${BONESTREAM_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/bonestream.pc.in ${PROJECT_BINARY_DIR}/bonestream.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/bonestream.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
