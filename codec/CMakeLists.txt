# codec/: the bitstream codecs. Depends on the C++ standard library alone, so that a player
# can embed the decoder with nothing else. Two libraries:
#   bonestream_decoder (bonestream::decoder): every codec source except those that touch
#     files: demuxer, BBA and FBA decoders (and encoders), sampling, the C API
#     (include/bonestream/bonestream.h). No file I/O, no dependency but the C/C++ runtime.
#   bonestream_codec (bonestream::codec): the decoder library plus file reading/writing and
#     the .bap/.fap text formats (what tools and the scene use).
file(GLOB CODEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# Files that touch files: *file_io.cpp (whole-file reads, atomic writes) and the .bap/.fap
# text formats.
set(CODEC_FILE_SOURCES ${CODEC_SOURCES})
list(FILTER CODEC_FILE_SOURCES INCLUDE REGEX "/(.*file_io|bap_text)\\.cpp$")
set(DECODER_SOURCES ${CODEC_SOURCES})
list(FILTER DECODER_SOURCES EXCLUDE REGEX "/(.*file_io|bap_text)\\.cpp$")

# Static by default; -DBUILD_SHARED_LIBS=ON makes it a shared library.
add_library(bonestream_decoder ${DECODER_SOURCES})
target_include_directories(bonestream_decoder PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(bonestream_decoder PROPERTIES
  EXPORT_NAME decoder
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
add_library(bonestream::decoder ALIAS bonestream_decoder)
# SPEC.md §6.5: no fused multiply-add may change a rounding (x86-64 g++ has no FMA without
# -march, but clang, emscripten and other targets contract by default).
target_compile_options(bonestream_decoder PRIVATE -ffp-contract=off)

add_library(bonestream_codec STATIC ${CODEC_FILE_SOURCES})
target_link_libraries(bonestream_codec PUBLIC bonestream_decoder)
set_target_properties(bonestream_codec PROPERTIES EXPORT_NAME codec POSITION_INDEPENDENT_CODE ON)
add_library(bonestream::codec ALIAS bonestream_codec)

install(TARGETS bonestream_decoder bonestream_codec
  EXPORT bonestreamTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
