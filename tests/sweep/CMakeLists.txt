# tests/sweep: chemopost sweep end to end (Python 3 + h5py from Debian), test_sweep.py.
# sweep_run (a 2 x 2 sweep of tests/run/small.ini) is also the reference of the three
# resume cases (fixture): stopped by SIGTERM, by SIGKILL of everything, by SIGKILL of the
# sweep alone; each must end with sweep_run's summary.
if(TARGET chemopost AND CP_PYTHON)
  set(_sw ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.py --exe $<TARGET_FILE:chemopost>
          --src ${CMAKE_SOURCE_DIR})
  add_test(NAME sweep_run COMMAND ${_sw} --work ${CMAKE_CURRENT_BINARY_DIR}/work_run run)
  set_tests_properties(sweep_run PROPERTIES LABELS unit TIMEOUT 120 FIXTURES_SETUP sweep_ref)
  foreach(case term kill orphan)
    add_test(NAME sweep_resume_${case}
             COMMAND ${_sw} --work ${CMAKE_CURRENT_BINARY_DIR}/work_${case}
                     --ref ${CMAKE_CURRENT_BINARY_DIR}/work_run ${case})
    set_tests_properties(sweep_resume_${case} PROPERTIES LABELS unit TIMEOUT 120
                         FIXTURES_REQUIRED sweep_ref)
  endforeach()
  add_test(NAME sweep_errors COMMAND ${_sw} --work ${CMAKE_CURRENT_BINARY_DIR}/work_errors errors)
  set_tests_properties(sweep_errors PROPERTIES LABELS unit TIMEOUT 120)
endif()
