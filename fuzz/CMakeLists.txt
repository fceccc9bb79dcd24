# Fuzz targets (issue 6). Each target is one file defining
# LLVMFuzzerTestOneInput. With BISAC_BUILD_FUZZERS (clang) it becomes a
# libFuzzer binary; with BISAC_BUILD_TESTS it is also linked with
# replay_main.cc into <target>_replay, which ctest runs over fuzz/corpus/<target>
# (label fuzz-replay), so every compiler replays the corpus.
set(BISAC_FUZZ_TARGETS scenario_campaign_fuzzer eval_args_fuzzer)

foreach(target IN LISTS BISAC_FUZZ_TARGETS)
  if(BISAC_BUILD_FUZZERS)
    add_executable(${target} ${target}.cc)
    target_link_libraries(${target} PRIVATE bisac::montecarlo)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endif()
  if(BISAC_BUILD_TESTS)
    add_executable(${target}_replay ${target}.cc replay_main.cc)
    target_link_libraries(${target}_replay PRIVATE bisac::montecarlo)
    target_compile_options(${target}_replay PRIVATE ${BISAC_DRIVER_COMPILE_OPTIONS})
    add_test(NAME fuzz_replay.${target}
             COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_replay.${target} PROPERTIES LABELS "fuzz-replay;asan-ci")
  endif()
endforeach()
