# Run by ctest (see cmake/example_test.cmake) with -DBIN_DIR -DSRC_DIR -DWORK -DCC
# -DPKG_CONFIG -DNM -DFLAGS -DSHARED. Fails (FATAL_ERROR) at the first difference.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(prefix ${WORK}/prefix)

# 1. install (the libraries are built first: ctest does not build)
run(${CMAKE_COMMAND} --build ${BIN_DIR} --target bonestream_decoder bonestream_codec)
run(${CMAKE_COMMAND} --install ${BIN_DIR} --prefix ${prefix})
foreach(f include/bonestream/bonestream.h include/bonestream/codec/fba_stream_decoder.hpp)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
file(GLOB_RECURSE pcs ${prefix}/*/bonestream.pc)
file(GLOB_RECURSE configs ${prefix}/*/bonestreamConfig.cmake)
if(NOT pcs OR NOT configs)
  message(FATAL_ERROR "bonestream.pc or bonestreamConfig.cmake not installed under ${prefix}")
endif()
list(GET pcs 0 pc)
get_filename_component(pc_dir ${pc} DIRECTORY)
get_filename_component(libdir ${pc_dir} DIRECTORY)

# 2. the decoder library does no file I/O and needs no other library: every bonestream
# symbol it uses it defines itself, and it calls no C or C++ file function.
file(GLOB libs ${libdir}/libbonestream_decoder.*)
foreach(lib ${libs})
  execute_process(COMMAND ${NM} -u ${lib} OUTPUT_VARIABLE undefined RESULT_VARIABLE rc1)
  execute_process(COMMAND ${NM} --defined-only ${lib} OUTPUT_VARIABLE defined RESULT_VARIABLE rc2)
  if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0)
    message(FATAL_ERROR "nm failed on ${lib}")
  endif()
  string(REGEX MATCHALL "[^\n]*(fopen|fread|fwrite|fstream|[^a-z_]open64|[^a-z_]open@|rename|unlink|gz|glm|draco|tinygltf)[^\n]*"
         bad "${undefined}")
  string(REGEX MATCHALL "U [^\n]*10bonestream[^\n]*" used "${undefined}")
  foreach(u ${used})
    string(REGEX REPLACE "^U +" "" sym "${u}")
    string(FIND "${defined}" " ${sym}\n" at)
    if(at EQUAL -1)
      list(APPEND bad "${sym} (not defined in the library)")
    endif()
  endforeach()
  if(bad)
    message(FATAL_ERROR "${lib} refers to file I/O or outside code:\n${bad}")
  endif()
endforeach()

# 3. build the example with pkg-config
set(ENV{PKG_CONFIG_PATH} ${pc_dir})
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs bonestream OUTPUT_VARIABLE pc_flags RESULT_VARIABLE rc
                OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config --cflags --libs bonestream failed")
endif()
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
separate_arguments(extra UNIX_COMMAND "${FLAGS}")
run(${CC} -std=c99 -Wall -Wextra -Wpedantic -Werror ${extra} ${SRC_DIR}/examples/c_player.c ${pc_flags}
    -o ${WORK}/c_player_pkgconfig)

# 4. build the example with find_package(bonestream)
run(${CMAKE_COMMAND} -S ${SRC_DIR}/examples -B ${WORK}/build -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_C_COMPILER=${CC} "-DCMAKE_C_FLAGS=${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}"
    -DCMAKE_BUILD_TYPE=RelWithDebInfo)
run(${CMAKE_COMMAND} --build ${WORK}/build)

# 5. run both on conformance streams; compare with the committed expected dumps. A player
# line is "<frame> <flag> <first values>"; the dump line of the same frame starts with the
# frame number, then (BBA) its K/I flag and bone b0's 16 values (%.17g both), or (FBA) every
# BAP set as b=v. Both are cut to what they share: BBA the first 19 fields; FBA the frame
# number and the first b=v (the player's I/P flag is not in the dump).
function(comparable kind line out)
  if(kind STREQUAL "fba")
    string(REGEX REPLACE "^([0-9]+)( [IP])?( [0-9]+=-?[0-9]+)?.*$" "\\1\\3" line "${line}")
  else()
    string(REGEX MATCH "^[^ ]+( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?( [^ ]+)?"
           line "${line}")
  endif()
  set(${out} "${line}" PARENT_SCOPE)
endfunction()

function(comparable_lines kind text out)
  string(REGEX REPLACE "\n$" "" text "${text}")
  string(REPLACE ";" "," text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(result "")
  foreach(line ${lines})
    comparable(${kind} "${line}" c)
    list(APPEND result "${c}")
  endforeach()
  set(${out} "${result}" PARENT_SCOPE)
endfunction()

file(GLOB streams ${SRC_DIR}/conformance/streams/*.fba)  # BBA: after the merge of the streaming core
list(LENGTH streams count)
if(count LESS 3)
  message(FATAL_ERROR "expected at least 3 conformance streams, found ${count}")
endif()
foreach(stream ${streams})
  string(REGEX REPLACE "\\.(fba|bba)$" ".expected.txt" expected_file ${stream})
  string(REGEX MATCH "(fba|bba)$" kind ${stream})
  file(READ ${expected_file} expected)
  comparable_lines(${kind} "${expected}" want)
  foreach(player c_player_pkgconfig build/c_player)
    foreach(chunk 1 7 4096)
      execute_process(COMMAND ${WORK}/${player} ${chunk} INPUT_FILE ${stream} RESULT_VARIABLE rc
                      OUTPUT_VARIABLE out ERROR_VARIABLE err)
      if(NOT rc EQUAL 0)
        message(FATAL_ERROR "${player} ${chunk} < ${stream}: exit ${rc}\n${err}")
      endif()
      comparable_lines(${kind} "${out}" got)
      if(NOT "${got}" STREQUAL "${want}")
        message(FATAL_ERROR "${player} ${chunk} < ${stream}:\n got  ${got}\n want ${want}")
      endif()
    endforeach()
  endforeach()
  list(LENGTH want frames)
  message(STATUS "${stream}: ${frames} frames as expected (pkg-config and find_package builds, chunks 1, 7, 4096)")
endforeach()
