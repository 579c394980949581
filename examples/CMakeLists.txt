# The examples as a user builds them against an installed bonestream:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/where/bonestream/is
#   cmake --build build-examples
cmake_minimum_required(VERSION 3.25)
project(bonestream_examples LANGUAGES C)

find_package(bonestream 0.1 REQUIRED)
add_executable(c_player c_player.c)
target_link_libraries(c_player PRIVATE bonestream::decoder)
