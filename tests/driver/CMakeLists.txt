cp_add_test(NAME test_units SOURCES test_units.c LABELS unit LIBS cpdriver)
cp_add_test(NAME test_scenario SOURCES test_scenario.c LABELS unit LIBS cpdriver
            ARGS ${CMAKE_SOURCE_DIR}/driver/scenarios)
