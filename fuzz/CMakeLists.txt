# fuzz/: libFuzzer targets, built only with -DBONESTREAM_FUZZ=ON and clang (scripts/fuzz.sh):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DBONESTREAM_FUZZ=ON -DBONESTREAM_WERROR=OFF -DBONESTREAM_BENCH=OFF
# Every fuzz/<name>_fuzzer.cpp is one program. The project libraries are instrumented for
# coverage (fuzzer-no-link) and built with ASan + UBSan, like the targets.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BONESTREAM_FUZZ needs clang (CC=clang CXX=clang++)")
endif()
set(BONESTREAM_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
foreach(lib bonestream_decoder bonestream_codec bonestream_scene bonestream_tools)
  target_compile_options(${lib} PRIVATE ${BONESTREAM_FUZZ_FLAGS})
  target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
endforeach()
file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cpp)
set(BONESTREAM_FUZZERS "")
foreach(src ${FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE bonestream_scene bonestream_codec)
  list(APPEND BONESTREAM_FUZZERS ${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${BONESTREAM_FUZZERS})
