# transport/tests: the live-streaming tests. The unit tests need no server; the broker tests
# start a mosquitto of their own on loopback ports and exit 77 (ctest: skipped) with a message
# when mosquitto is not installed.
find_package(GTest REQUIRED)
include(GoogleTest)
function(transport_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE bonestream_transport bonestream_tools GTest::gtest)
  target_compile_definitions(${name} PRIVATE
    BONESTREAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BONESTREAM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
endfunction()

foreach(name live_message_test live_receiver_test dash_live_test)
  transport_test(${name})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

# With a broker: the tools end to end (bba_live -> mosquitto -> bba_recv), and the bounded soak.
transport_test(mqtt_live_test)
add_dependencies(mqtt_live_test bba_live bba_recv bba_decode bap_encode)
add_test(NAME mqtt_live_test COMMAND mqtt_live_test)
set_tests_properties(mqtt_live_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

transport_test(live_soak)
# `make test`: 10 s of stream, 10 receivers; `make soak`: 60 s, 50 receivers (bench/RESULTS.md)
add_test(NAME live_soak_bounded COMMAND live_soak --seconds 10 --receivers 10)
set_tests_properties(live_soak_bounded PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# the nginx/DASH soak: 5 s, 6 receivers (release runs only: `_slow`; correctness of the DASH
# path is in dash_live_test and http_nginx_test); `make soak` runs 60 s / 50
if(BONESTREAM_HAVE_HTTP)
  add_test(NAME live_soak_dash_slow COMMAND live_soak --transport dash --seconds 5 --receivers 6)
  set_tests_properties(live_soak_dash_slow PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# HTTP input against an nginx the test starts itself (needs libcurl in the transport library).
if(BONESTREAM_HAVE_HTTP)
  transport_test(http_nginx_test)
  add_dependencies(http_nginx_test bba_live bba_recv bba_decode bap_encode)
  add_test(NAME http_nginx_test COMMAND http_nginx_test)
  set_tests_properties(http_nginx_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
