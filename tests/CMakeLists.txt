# tests/: GoogleTest. Every tests/*_test.cpp is one test program, registered with ctest
# (gtest_discover_tests), so a new file needs no CMake edit.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE bonestream_tools GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    BONESTREAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BONESTREAM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
    BONESTREAM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# the reference FBA encoder's test links it (conformance/reference_fba/)
target_link_libraries(fba_reference_encoder_test PRIVATE bonestream_reference_fba)
