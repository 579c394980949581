# bench/: Google Benchmark programs (every bench/*_bench.cpp). Not run by `make test`;
# `make bench` runs them and the rate-distortion study.
find_package(benchmark REQUIRED)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE bonestream_tools benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    BONESTREAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BONESTREAM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
endforeach()

# bench/acl_compare: only with -DBONESTREAM_ACL_DIR=/path/to/acl (a checkout outside the tree).
set(BONESTREAM_ACL_DIR "" CACHE PATH "ACL checkout (github.com/nfrechette/acl) for bench/acl_compare; empty: not built")
if(BONESTREAM_ACL_DIR)
  add_subdirectory(acl_compare)
endif()
