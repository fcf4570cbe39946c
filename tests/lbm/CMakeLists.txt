cp_add_test(NAME test_lbm_equivalence SOURCES test_lbm_equivalence.c lbm_reference.c LABELS unit)
