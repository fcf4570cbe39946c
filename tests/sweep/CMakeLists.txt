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

# MPI sweeps (CP_MPI builds, label mpi): test_sweep_mpi.py against sweep_run's reference
if(TARGET chemopost AND CP_PYTHON AND CP_MPI_ENABLED AND CP_MPIEXEC)
  set(_swm ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_mpi.py --exe $<TARGET_FILE:chemopost>
           --src ${CMAKE_SOURCE_DIR} --mpirun ${CP_MPIEXEC} --ref ${CMAKE_CURRENT_BINARY_DIR}/work_run)
  foreach(case same kill rank term fail)
    add_test(NAME sweep_mpi_${case}
             COMMAND ${_swm} --work ${CMAKE_CURRENT_BINARY_DIR}/work_mpi_${case} ${case})
    # two ranks: CTest counts them as two processors. No leak check (Asan build): Open
    # MPI's components leave ~120 kB allocated at MPI_Finalize, from dlopen'ed modules
    # that no suppression can name; the sweep's own code is leak-checked by the serial
    # sweep tests above, and sweep_mpi.c allocates nothing.
    set_tests_properties(sweep_mpi_${case} PROPERTIES LABELS "unit;mpi" TIMEOUT 180
                         PROCESSORS 2 FIXTURES_REQUIRED sweep_ref
                         ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endforeach()
endif()
