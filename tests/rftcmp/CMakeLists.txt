# tests/rftcmp: `chemopost rft` (issue 7, paper Sec. III C): run tests/run/small.ini
# with snapshots, drive the RFT filament with a snapshot's flow, check the run-file
# layout of the result and that damaged flow files are refused (exit 4).
if(TARGET chemopost AND CP_PYTHON)
  add_test(NAME rftcmp_layout
           COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_rftcmp.py
                   --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work)
  # chemopost rft frees everything on its error exits too: leak-checked under Asan
  set_tests_properties(rftcmp_layout PROPERTIES LABELS unit TIMEOUT 180)
endif()

# chemopost rft --time-dependent (linear in time between snapshots, exact for a
# linear-in-time flow) and --points N, on synthetic flow files
if(TARGET chemopost AND CP_PYTHON)
  add_test(NAME rftcmp_timedep
           COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_rft_timedep.py
                   --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work_timedep)
  set_tests_properties(rftcmp_timedep PROPERTIES LABELS unit TIMEOUT 60)
endif()

# the Fig. 3 comparison pipeline (driver/scenarios/fig3.sh) end to end on the
# tiny scene: both frequencies and their difference in summary.txt, the figure
if(TARGET chemopost AND CP_PYTHON)
  add_test(NAME rftcmp_fig3_pipeline
           COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fig3_pipeline.py
                   --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work_fig3)
  set_tests_properties(rftcmp_fig3_pipeline PROPERTIES LABELS validation TIMEOUT 180)
  # fig3.ini must stay default.ini without the passive post: this fails when
  # default.ini is calibrated and fig3.ini still has the old values
  add_test(NAME rftcmp_fig3_ini
           COMMAND ${CP_PYTHON} ${CMAKE_SOURCE_DIR}/driver/scenarios/fig3_compare.py check-ini
                   ${CMAKE_SOURCE_DIR}/driver/scenarios/default.ini
                   ${CMAKE_SOURCE_DIR}/driver/scenarios/fig3.ini)
  set_tests_properties(rftcmp_fig3_ini PROPERTIES LABELS unit TIMEOUT 30)
endif()
