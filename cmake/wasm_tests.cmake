# ctest `wasm_conformance_test` and `player_browser_test` (release build only; the ASan build
# has no use for them): the decoder compiled with emscripten into ${CMAKE_BINARY_DIR}/wasm
# (wasm/build.sh), decoded under node against every conformance stream, and the player page
# driven in Debian's headless chromium (player/test/). Each prints a SKIP line and exits 77
# when emcmake, node, the player's npm packages or chromium are missing. The first run compiles the
# decoder with em++ (measured: 12 min on the shared 2-core machine at load 19; later runs reuse it).
if(NOT BONESTREAM_SANITIZE)
  add_test(NAME wasm_conformance_test
    COMMAND bash ${PROJECT_SOURCE_DIR}/wasm/test/run_conformance.sh ${CMAKE_BINARY_DIR}/wasm ${PROJECT_SOURCE_DIR})
  set_tests_properties(wasm_conformance_test PROPERTIES TIMEOUT 1500 SKIP_RETURN_CODE 77 RESOURCE_LOCK wasm_build)
  add_test(NAME player_browser_test
    COMMAND bash ${PROJECT_SOURCE_DIR}/player/test/run_browser_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(player_browser_test PROPERTIES TIMEOUT 1500 SKIP_RETURN_CODE 77 RESOURCE_LOCK wasm_build)
endif()
