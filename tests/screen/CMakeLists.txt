# tests/screen: scripts/oscillation_screen.py (issue 18, item 4: the RFT screen over
# kappa_b x site) on a 2 x 2 subset, 10 min of post time per case in a synthetic frozen
# flow: the CSV against the rft files, a rerun does nothing and writes the same bytes,
# resume after a stop and after a lost case, a changed configuration refused, --sim.
if(TARGET chemopost AND CP_PYTHON)
  add_test(NAME screen_oscillation
           COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_oscillation_screen.py
                   --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(screen_oscillation PROPERTIES LABELS unit TIMEOUT 300)
endif()
