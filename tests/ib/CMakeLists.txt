cp_add_test(NAME test_ib_unit SOURCES test_ib_unit.c LABELS unit TIMEOUT 120)
