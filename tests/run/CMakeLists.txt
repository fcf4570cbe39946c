# tests/run: the chemopost program end to end (Python 3 + h5py from Debian).
# Cases: errors (exit codes and messages), golden (time series vs golden_small.csv),
# threads (1 vs 2 threads bitwise), restart (SIGKILL + --restart bitwise), layout
# (XDMF references, H5MD groups, /analysis); faults_* in test_faults.py.
if(TARGET chemopost AND CP_PYTHON)
  foreach(case errors golden threads restart layout)
    add_test(NAME run_${case}
             COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_run.py
                     --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                     --work ${CMAKE_CURRENT_BINARY_DIR}/work_${case} ${case})
    set_tests_properties(run_${case} PROPERTIES LABELS unit TIMEOUT 120)
  endforeach()
  # Every exit of `chemopost run` (errors, blow-ups, signals) frees what it
  # holds, so LeakSanitizer checks the error paths as well (Asan build).
  # Faults (issue 9): random SIGKILLs + restarts (bitwise vs uninterrupted), disk full on a
  # 256 KiB tmpfs and a read-only mount (root only; SKIP lines otherwise). test_faults.py.
  foreach(case kills diskfull readonly)
    add_test(NAME run_faults_${case}
             COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_faults.py
                     --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                     --work ${CMAKE_CURRENT_BINARY_DIR}/work_faults_${case} ${case})
    set_tests_properties(run_faults_${case} PROPERTIES LABELS unit TIMEOUT 120)
  endforeach()
  # Issue 19: 2000 random SIGKILLs (CP_STRESS_KILLS), two runs at once, restarts after each;
  # its last line counts the lost or unopenable run files. Label long: not in `make test`;
  # `nice -n 19 ctest -L long -R stress` (about 1 s per kill on the loaded 2-core machine).
  add_test(NAME run_stress_kills
           COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/stress_kills.py
                   --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work_stress_kills)
  set_tests_properties(run_stress_kills PROPERTIES LABELS long TIMEOUT 14400)
endif()
