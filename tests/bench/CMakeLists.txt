# Smoke test of the benchmark harness: every whole-step case builds its scene
# from the shipped scenario files, runs, prints its phase shares and its
# paired ratio to the LBM sweep, for 1 and 2 threads (no time is asserted:
# perf/README.md). 4 ratio lines expected, no setup failure, exit 0.
if(TARGET bench AND TARGET cpdriver)
  add_test(NAME bench_step_smoke
    COMMAND sh -c "out=$($<TARGET_FILE:bench> --kernel step-fig1,step-fig8a --threads 1,2 --reps 5 --min-time 0.01) || exit 1; echo \"$out\" | grep -v '^{'; n=$(echo \"$out\" | grep -c 'median ratio'); p=$(echo \"$out\" | grep -c 'beads, phases:'); test \"$n\" = 4 && test \"$p\" = 4")
  set_tests_properties(bench_step_smoke PROPERTIES LABELS "unit" TIMEOUT 300)
endif()
