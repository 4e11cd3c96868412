# Google Benchmark suites mirroring kernels/: each bench/*Bench.cpp is one suite.
file(GLOB GRAINS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Bench.cpp)
if(GRAINS_BENCH_SOURCES)
  add_executable(grains_bench ${GRAINS_BENCH_SOURCES})
  target_link_libraries(grains_bench PRIVATE grains_engine grains_warnings benchmark::benchmark_main)
endif()

# Loops that tell whether two CPUs share a core and how steadily they run
# (bench/vcpu_sharing runs them).
find_package(Threads REQUIRED)
add_executable(grains_vcpu_probe ${CMAKE_CURRENT_SOURCE_DIR}/VcpuProbe.cpp)
target_include_directories(grains_vcpu_probe SYSTEM PRIVATE ${GRAINS_XSIMD_INCLUDES})
target_link_libraries(grains_vcpu_probe PRIVATE grains_flags grains_warnings Threads::Threads)
# xsimd's horizontal add inlines GCC 12's deliberately undefined AVX-512 registers (as in
# the engine's kernels, ../CMakeLists.txt).
target_compile_options(grains_vcpu_probe PRIVATE -Wno-uninitialized -Wno-maybe-uninitialized)
