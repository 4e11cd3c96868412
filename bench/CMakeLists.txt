# Google Benchmark suites mirroring kernels/: each bench/*Bench.cpp is one suite.
file(GLOB GRAINS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Bench.cpp)
if(GRAINS_BENCH_SOURCES)
  add_executable(grains_bench ${GRAINS_BENCH_SOURCES})
  target_link_libraries(grains_bench PRIVATE grains_engine grains_warnings benchmark::benchmark_main)
endif()
