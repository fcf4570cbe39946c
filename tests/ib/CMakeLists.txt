cp_add_test(NAME test_ib_unit SOURCES test_ib_unit.c LABELS unit TIMEOUT 120)
cp_add_test(NAME test_ib_drag SOURCES test_ib_drag.c LABELS validation TIMEOUT 300)
