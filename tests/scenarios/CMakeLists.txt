# tests/scenarios: the paper's scenario files (driver/scenarios, issue 6).
# Cases: info (every driver/scenarios/*.ini passes `chemopost info` and runs
# 1 s of physical time; the glob is taken when the test runs, so new files are
# covered), upright (a 60 s fig1.ini run: the central CAT post stays upright,
# the bound and its reasoning in test_scenarios.py), sweeps (every
# driver/scenarios/sweeps/*.ini passes `chemopost sweep --dry-run`), seed (the
# per-post tilt: mirror symmetry without it, the seed kept with it, 1 = 2 threads).
if(TARGET chemopost AND CP_PYTHON)
  # the upright run is 36k steps: 10-20 s in double; the sanitizer build runs 20 s of it
  set(CP_UPRIGHT_DURATION 60s)
  if(CMAKE_BUILD_TYPE STREQUAL "Asan")
    set(CP_UPRIGHT_DURATION 20s)
  endif()
  foreach(case info upright sweeps seed)
    add_test(NAME scenarios_${case}
             COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_scenarios.py
                     --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                     --work ${CMAKE_CURRENT_BINARY_DIR}/work_${case}
                     --duration ${CP_UPRIGHT_DURATION} ${case})
    set_tests_properties(scenarios_${case} PROPERTIES LABELS unit TIMEOUT 300)
  endforeach()
endif()
