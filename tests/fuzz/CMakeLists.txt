# Bad input: the scenario reader under a fuzzer, and explicit bad-input tests.
#
# fuzz_scenario_regressions: the fuzz target with a plain main (fuzz_main.c), run by
# CTest over the seed corpus and the saved crash inputs; under
# CMAKE_BUILD_TYPE=Asan every one also runs under address+undefined checks.
cp_add_test(NAME fuzz_scenario_regressions SOURCES fuzz_scenario.c fuzz_main.c LABELS unit
            LIBS cpdriver ARGS ${CMAKE_CURRENT_SOURCE_DIR}/regressions ${CMAKE_CURRENT_SOURCE_DIR}/corpus
            TIMEOUT 120) # hangs were findings too
cp_add_test(NAME test_bad_input SOURCES test_bad_input.c LABELS unit LIBS cpdriver
            ARGS ${CMAKE_CURRENT_SOURCE_DIR}/bad)

# CP_FUZZ=ON (clang only): the libFuzzer binary fuzz_scenario. run-campaign.sh
# configures such a build (it also passes -fsanitize=fuzzer-no-link so that
# the driver library carries coverage instrumentation).

option(CP_FUZZ "build the libFuzzer target tests/fuzz (clang)" OFF)
if(CP_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CP_FUZZ=ON needs clang (CC=clang): libFuzzer is part of clang")
  endif()
  add_executable(fuzz_scenario fuzz_scenario.c)
  target_link_libraries(fuzz_scenario PRIVATE cpdriver)
  target_compile_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)
endif()
