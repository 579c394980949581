# The decoder compiled to WebAssembly (make wasm): configure this folder with emcmake, e.g.
#   emcmake cmake -S wasm -B build-wasm -DCMAKE_BUILD_TYPE=Release && cmake --build build-wasm
# (ENVIRONMENT=web,worker: emscripten 3.1.6's node support breaks in an ES module; under node
# js/bonestream.mjs reads the .wasm itself and hands it over as wasmBinary.)
# It builds codec/'s bonestream_decoder (no file I/O, no scene) and links it with the glue of
# src/bonestream_glue.c into bonestream_core.mjs + bonestream_core.wasm, an ES module factory
# that js/bonestream.mjs wraps in a JS API (wasm/README.md).
cmake_minimum_required(VERSION 3.25)
project(bonestream_wasm VERSION 0.1.0 LANGUAGES C CXX)
if(NOT EMSCRIPTEN)
  message(FATAL_ERROR "wasm/ is built with emscripten: emcmake cmake -S wasm -B build-wasm")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
include(GNUInstallDirs)
add_compile_options(-Wall -Wextra -Wpedantic -Werror)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../codec codec EXCLUDE_FROM_ALL)

add_executable(bonestream_core src/bonestream_glue.c src/bap_table_glue.cpp)
target_link_libraries(bonestream_core PRIVATE bonestream_decoder)
set_target_properties(bonestream_core PROPERTIES SUFFIX ".mjs" RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/dist)
# The exported C functions: every bs_* of bonestream.h and the glue's bsw_* accessors.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/exports.txt)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/src/exports.txt BSW_EXPORTS REGEX "^_")
list(JOIN BSW_EXPORTS "," BSW_EXPORT_LIST)
target_link_options(bonestream_core PRIVATE
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createBonestreamCore
  -sENVIRONMENT=web,worker -sALLOW_MEMORY_GROWTH=1 -sFILESYSTEM=0
  -sEXPORTED_FUNCTIONS=${BSW_EXPORT_LIST}
  -sEXPORTED_RUNTIME_METHODS=UTF8ToString
  --no-entry)
# The JS API beside the module (copied again whenever js/bonestream.mjs changes).
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/dist/bonestream.mjs
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/js/bonestream.mjs ${CMAKE_BINARY_DIR}/dist/bonestream.mjs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/js/bonestream.mjs)
add_custom_target(bonestream_js ALL DEPENDS ${CMAKE_BINARY_DIR}/dist/bonestream.mjs)
