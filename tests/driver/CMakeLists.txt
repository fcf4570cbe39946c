cp_add_test(NAME test_units SOURCES test_units.c LABELS unit LIBS cpdriver)
cp_add_test(NAME test_scenario SOURCES test_scenario.c LABELS unit LIBS cpdriver
            ARGS ${CMAKE_SOURCE_DIR}/driver/scenarios)
cp_add_test(NAME test_sim_tau1 SOURCES test_sim_tau1.c LABELS unit LIBS cpdriver
            ARGS ${CMAKE_SOURCE_DIR}/tests/run/small.ini ${CMAKE_CURRENT_BINARY_DIR}/sim_tau1.ckpt)
