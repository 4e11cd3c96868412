cmake_minimum_required(VERSION 3.25)
project(grains VERSION 0.1.0 LANGUAGES C CXX)

# Options: every dependency comes from Debian packages through find_package or
# pkg-config; nothing is vendored or downloaded at configure time.
option(GRAINS_NATIVE "Compile with -march=native (the SIMD width follows the host)" ON)
option(GRAINS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRAINS_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(GRAINS_MPI "Build grains-mpi, the MPI ensemble front end (when MPI is found)" ON)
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
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "grains: MPI not found; grains-mpi is not built")
  endif()
endif()

# Provenance: commit and flags are baked into the binary and stored in every output file;
# the commit is read at every build (cmake/GitCommit.cmake), not once at configure time.
set(GRAINS_GIT_COMMIT_HEADER ${CMAKE_BINARY_DIR}/generated/GrainsGitCommit.hpp)
add_custom_target(grains_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${GRAINS_GIT_COMMIT_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${GRAINS_GIT_COMMIT_HEADER}
  COMMENT "grains: reading the git commit")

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
list(FILTER GRAINS_SOURCES EXCLUDE REGEX ".*/protocols/(cli/main|mpi/.*)\\.cpp$")
add_library(grains_engine STATIC ${GRAINS_SOURCES})
# The flags of this build type, for the provenance (the regression suite keys on them).
string(TOUPPER "${CMAKE_BUILD_TYPE}" GRAINS_BUILD_TYPE)
# Installed and exported as grains::grains (libgrains.a); docs/library.md.
add_library(grains::grains ALIAS grains_engine)
set_target_properties(grains_engine PROPERTIES EXPORT_NAME grains OUTPUT_NAME grains)
target_compile_features(grains_engine PUBLIC cxx_std_20)
add_dependencies(grains_engine grains_git_commit)
target_include_directories(grains_engine PRIVATE ${CMAKE_BINARY_DIR}/generated)
# GCC 12 reports the deliberately undefined registers of its own AVX-512 intrinsics
# (_mm512_undefined_pd) as uninitialised once they are inlined into the SIMD kernels and
# the force pass's gathers (and the list's placement of the gather table).
set_source_files_properties(kernels/PairForceSimdSeed.cpp kernels/PairForceSimdLammps.cpp
  core/VerletList.cpp PROPERTIES COMPILE_OPTIONS "-Wno-uninitialized;-Wno-maybe-uninitialized")
# The integrator writes its FMAs out so that its results do not depend on where the
# compiler fuses a * b + c; GCC's C++ default (-ffp-contract=fast) would still re-fuse
# them (fma(dt, v, x s) became fma(x, s, dt v)), and a step's bits then depended on
# whether the box remap ran inside kick-drift or before it.
set_source_files_properties(kernels/Integrator.cpp PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-Wno-uninitialized;-Wno-maybe-uninitialized")
include(GNUInstallDirs)
target_include_directories(grains_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/grains>)
target_link_libraries(grains_engine
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus CLI11::CLI11
         PkgConfig::FFTW3 ${HDF5_C_LIBRARIES} grains_flags
  PRIVATE $<BUILD_INTERFACE:grains_warnings>)
target_include_directories(grains_engine SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS} ${GRAINS_XSIMD_INCLUDES})
target_compile_definitions(grains_engine PUBLIC ${HDF5_C_DEFINITIONS}
  GRAINS_VERSION="${PROJECT_VERSION}"
  GRAINS_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${GRAINS_BUILD_TYPE}}$<$<BOOL:${GRAINS_NATIVE}>: -march=native>$<$<BOOL:${GRAINS_SANITIZE}>: -fsanitize=address,undefined>"
  GRAINS_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
add_executable(grains protocols/cli/main.cpp)
target_link_libraries(grains PRIVATE grains_engine grains_warnings)

# The same front end with the samples shared among MPI ranks (protocols/mpi/); only the
# front end links MPI, so the engine and `grains` stay free of it.
if(GRAINS_MPI AND MPI_CXX_FOUND)
  add_executable(grains-mpi protocols/cli/main.cpp protocols/mpi/MpiWorkerGroup.cpp)
  target_link_libraries(grains-mpi PRIVATE grains_engine grains_warnings MPI::MPI_CXX)
  target_compile_definitions(grains-mpi PRIVATE GRAINS_HAVE_MPI=1)
endif()

# Install: the grains binary, the engine library with its headers, and the CMake package
# (cmake/grainsConfig.cmake.in) for find_package(grains).
include(CMakePackageConfigHelpers)
set(GRAINS_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/grains)
install(TARGETS grains RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The accuracy study's table, which `grains run --explain` looks for beside an installed binary.
install(FILES results/accuracy/study.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/grains/accuracy
        OPTIONAL)
install(TARGETS grains_engine grains_flags EXPORT grainsTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core kernels protocols DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grains
        FILES_MATCHING PATTERN "*.hpp" PATTERN "*.ipp")
install(EXPORT grainsTargets NAMESPACE grains:: DESTINATION ${GRAINS_PACKAGE_DIR})
configure_package_config_file(cmake/grainsConfig.cmake.in
  ${CMAKE_BINARY_DIR}/grainsConfig.cmake INSTALL_DESTINATION ${GRAINS_PACKAGE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/grainsConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/grainsConfig.cmake ${CMAKE_BINARY_DIR}/grainsConfigVersion.cmake
        DESTINATION ${GRAINS_PACKAGE_DIR})

if(GRAINS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(GRAINS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
