# ctest `installed_package_example`: installs this build into a temporary prefix, builds
# examples/c_player.c against the installed package twice (pkg-config, and
# find_package(bonestream) through examples/CMakeLists.txt), runs both on conformance
# streams fed through standard input and compares every line with the stream's committed
# expected dump (conformance/streams/*.expected.txt). Also checks that the installed decoder
# library calls no file I/O. Script: cmake/install_example_test_run.cmake.
find_program(BONESTREAM_PKG_CONFIG pkg-config)
find_program(BONESTREAM_NM nm)
set(BONESTREAM_EXAMPLE_FLAGS "")
if(BONESTREAM_SANITIZE)
  set(BONESTREAM_EXAMPLE_FLAGS "-fsanitize=address,undefined")
endif()
if(BONESTREAM_PKG_CONFIG AND BONESTREAM_NM)
  add_test(NAME installed_package_example
    COMMAND ${CMAKE_COMMAND}
      -DBIN_DIR=${CMAKE_BINARY_DIR}
      -DSRC_DIR=${PROJECT_SOURCE_DIR}
      -DWORK=${CMAKE_BINARY_DIR}/installed_package_example
      -DCONFIG=$<CONFIG>
      -DCC=${CMAKE_C_COMPILER}
      -DPKG_CONFIG=${BONESTREAM_PKG_CONFIG}
      -DNM=${BONESTREAM_NM}
      -DFLAGS=${BONESTREAM_EXAMPLE_FLAGS}
      -DSHARED=${BUILD_SHARED_LIBS}
      -P ${PROJECT_SOURCE_DIR}/cmake/install_example_test_run.cmake)
  set_tests_properties(installed_package_example PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
else()
  message(STATUS "installed_package_example test disabled: needs pkg-config and nm")
endif()

# The example built in-tree too (bin/c_player): the C header compiles as strict C99.
add_executable(c_player ${PROJECT_SOURCE_DIR}/examples/c_player.c)
target_link_libraries(c_player PRIVATE bonestream::decoder)
set_target_properties(c_player PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF LINKER_LANGUAGE CXX)
