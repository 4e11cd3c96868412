# One GoogleTest executable: each tests/*Test.cpp holds the tests of one component.
file(GLOB GRAINS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Test.cpp)
add_executable(grains_tests ${GRAINS_TEST_SOURCES})
target_link_libraries(grains_tests PRIVATE grains_engine grains_warnings GTest::gtest_main)
target_compile_definitions(grains_tests PRIVATE
  GRAINS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GRAINS_BINARY="$<TARGET_FILE:grains>")
add_dependencies(grains_tests grains)
if(TARGET grains-mpi)
  target_compile_definitions(grains_tests PRIVATE GRAINS_MPI_BINARY="$<TARGET_FILE:grains-mpi>")
  add_dependencies(grains_tests grains-mpi)
endif()
include(GoogleTest)
# Passive waiting: on a loaded 2-core machine libgomp's spinning threads steal the cores
# their partners need, and a two-thread test takes seconds instead of milliseconds.
# Labels: `lammps` needs the lmp binary, `slow` takes seconds in Release (minutes under
# the sanitizers: the debug-sanitize preset skips both), `regression` compares with
# results/golden/. Each test is discovered by exactly one of the calls below.
set(GRAINS_LAMMPS_TESTS "LammpsCrossValidation.*")
set(GRAINS_SLOW_TESTS
    "EnsembleRun.*:MpiEnsemble.*:PaperPhysics.*:Protocol.*:HardCasesLong*:FaultsKill.*"
    ":CheckpointSample.*"
    ":Conservation.EnergyIsBoundedWithoutDampingOverALongRun"
    ":Conservation.LinearMomentumIsConservedToRoundOffWithoutGlobalDrag"
    ":Hdf5Layout.*:PythonExample.*:PackageInstall.*"
    # Under a second in Release, 25-40 s each in the sanitizer build:
    ":Conservation.EnergyOnlyDecreasesWithUndampedFriction"
    ":BadResultFile.FailedForcedRunsLeaveTheOldResultUntouched"
    # Seconds in Release, one to two minutes each in the sanitizer build:
    ":Dump.*:StrainCorrelation.EshelbyInclusionIsFourFoldWithInverseSquareDecay")
string(JOIN "" GRAINS_SLOW_TESTS ${GRAINS_SLOW_TESTS})
set(GRAINS_REGRESSION_TESTS "*/Regression.*")
set(GRAINS_TEST_PROPERTIES TIMEOUT 900 ENVIRONMENT OMP_WAIT_POLICY=passive)
gtest_discover_tests(grains_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${GRAINS_LAMMPS_TESTS}"
                     PROPERTIES ${GRAINS_TEST_PROPERTIES} LABELS lammps)
gtest_discover_tests(grains_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${GRAINS_SLOW_TESTS}"
                     PROPERTIES ${GRAINS_TEST_PROPERTIES} LABELS slow)
gtest_discover_tests(grains_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${GRAINS_REGRESSION_TESTS}"
                     PROPERTIES ${GRAINS_TEST_PROPERTIES} LABELS regression)
gtest_discover_tests(grains_tests DISCOVERY_TIMEOUT 60
  TEST_FILTER "-${GRAINS_LAMMPS_TESTS}:${GRAINS_SLOW_TESTS}:${GRAINS_REGRESSION_TESTS}"
  PROPERTIES ${GRAINS_TEST_PROPERTIES})
# The thread loops and the determinism checks once more on OpenMP regions instead of the
# engine's own WorkerTeam (core/ThreadTeam.hpp): both must give the same bits.
gtest_discover_tests(grains_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "openmp_team."
  TEST_FILTER "*ThreadTeamTest.*:Determinism*"
  PROPERTIES TIMEOUT 900 ENVIRONMENT GRAINS_THREAD_TEAM=openmp)

add_subdirectory(fuzz)
