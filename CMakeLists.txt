cmake_minimum_required(VERSION 3.25)
project(grains VERSION 0.1.0 LANGUAGES C CXX)

# Options: every dependency comes from Debian packages through find_package or
# pkg-config; nothing is vendored or downloaded at configure time.
option(GRAINS_NATIVE "Compile with -march=native (the SIMD width follows the host)" ON)
option(GRAINS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRAINS_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(GRAINS_MPI "Build the MPI ensemble path (OpenMPI)" OFF)
option(GRAINS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(xsimd REQUIRED)
# Debian's xsimd target names an `xtl` link library that no Debian package provides;
# xsimd is header-only, so take its include directories alone.
get_target_property(GRAINS_XSIMD_INCLUDES xsimd INTERFACE_INCLUDE_DIRECTORIES)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
if(GRAINS_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

# Provenance: commit and flags are baked into the binary and stored in every output file.
execute_process(COMMAND git -C ${CMAKE_SOURCE_DIR} describe --always --dirty --abbrev=12
                OUTPUT_VARIABLE GRAINS_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GRAINS_GIT_COMMIT)
  set(GRAINS_GIT_COMMIT "unknown")
endif()

add_library(grains_warnings INTERFACE)
target_compile_options(grains_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion)

add_library(grains_flags INTERFACE)
if(GRAINS_NATIVE)
  target_compile_options(grains_flags INTERFACE -march=native)
endif()
if(GRAINS_SANITIZE)
  target_compile_options(grains_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(grains_flags INTERFACE -fsanitize=address,undefined)
endif()

# The engine library: core (state, geometry, I/O), kernels (hot loops), protocols
# (procedures and measurements). The command-line front end is built separately.
file(GLOB_RECURSE GRAINS_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/core/*.cpp ${CMAKE_SOURCE_DIR}/kernels/*.cpp
     ${CMAKE_SOURCE_DIR}/protocols/*.cpp)
list(FILTER GRAINS_SOURCES EXCLUDE REGEX ".*/protocols/cli/main\\.cpp$")
add_library(grains_engine STATIC ${GRAINS_SOURCES})
# GCC 12 reports the deliberately undefined registers of its own AVX-512 intrinsics
# (_mm512_undefined_pd) as uninitialised once they are inlined into the SIMD kernels.
set_source_files_properties(kernels/PairForceSimdSeed.cpp kernels/PairForceSimdLammps.cpp
  PROPERTIES COMPILE_OPTIONS "-Wno-uninitialized;-Wno-maybe-uninitialized")
target_include_directories(grains_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(grains_engine
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus CLI11::CLI11
         PkgConfig::FFTW3 ${HDF5_C_LIBRARIES} grains_flags
  PRIVATE grains_warnings)
target_include_directories(grains_engine SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS} ${GRAINS_XSIMD_INCLUDES})
target_compile_definitions(grains_engine PUBLIC ${HDF5_C_DEFINITIONS}
  GRAINS_VERSION="${PROJECT_VERSION}" GRAINS_GIT_COMMIT="${GRAINS_GIT_COMMIT}"
  GRAINS_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE}$<$<BOOL:${GRAINS_NATIVE}>: -march=native>"
  GRAINS_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
if(GRAINS_MPI)
  target_link_libraries(grains_engine PUBLIC MPI::MPI_CXX)
  target_compile_definitions(grains_engine PUBLIC GRAINS_HAVE_MPI=1)
endif()

add_executable(grains protocols/cli/main.cpp)
target_link_libraries(grains PRIVATE grains_engine grains_warnings)

if(GRAINS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(GRAINS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
