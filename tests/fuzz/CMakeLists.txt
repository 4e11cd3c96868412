# The fuzz targets' corpus, replayed through the targets without libFuzzer (any compiler):
# every input the fuzzer ever kept keeps honouring the parsers' contracts. The fuzzing
# itself (clang + libFuzzer, bounded time) is scripts/fuzz.sh.
foreach(target IN ITEMS SceneParser LammpsData)
  string(TOLOWER ${target} lower)
  add_executable(fuzz_replay_${lower} ${CMAKE_CURRENT_SOURCE_DIR}/${target}Fuzz.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/CorpusReplayMain.cpp)
  target_link_libraries(fuzz_replay_${lower} PRIVATE grains_engine grains_warnings)
endforeach()
add_test(NAME FuzzCorpus.SceneParser
         COMMAND fuzz_replay_sceneparser ${CMAKE_CURRENT_SOURCE_DIR}/corpus/scene)
add_test(NAME FuzzCorpus.LammpsData
         COMMAND fuzz_replay_lammpsdata ${CMAKE_CURRENT_SOURCE_DIR}/corpus/lammps)
set_tests_properties(FuzzCorpus.SceneParser FuzzCorpus.LammpsData PROPERTIES LABELS fuzz
                     TIMEOUT 300)
