# codec/: the bitstream codecs. Depends on the C++ standard library alone, so that a player
# can embed the decoder with nothing else.
file(GLOB CODEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bonestream_codec STATIC ${CODEC_SOURCES})
target_include_directories(bonestream_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_library(bonestream::codec ALIAS bonestream_codec)
