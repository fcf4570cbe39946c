# tests/limits: where each method fails and that chemopost refuses or detects it
# (issue 8), and the Stokes-limit time scaling.
cp_add_test(NAME test_stokes_scale SOURCES test_stokes_scale.c LABELS validation LIBS cpdriver
            TIMEOUT 60)
# Each method's limit refused at setup or stopped by the run watchdog (test_limits.py,
# the chemopost program end to end, each case a few seconds).
if(TARGET chemopost AND CP_PYTHON)
  foreach(case tau mach diffusion peclet springs stokes cellre)
    add_test(NAME limits_${case}
             COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_limits.py
                     --exe $<TARGET_FILE:chemopost> --work ${CMAKE_CURRENT_BINARY_DIR}/work_${case}
                     ${case})
    set_tests_properties(limits_${case} PROPERTIES LABELS unit TIMEOUT 60)
  endforeach()
  # exit 1/3 paths return without freeing (as tests/run run_errors, issue 9)
  set_tests_properties(limits_tau limits_mach limits_diffusion limits_peclet limits_springs
                       limits_stokes limits_cellre PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
# serial: the 2-core machine is shared, and two threads stall under load (the
# result does not depend on the thread count: tests/step test_step_threads)
set_tests_properties(test_stokes_scale PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
