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
