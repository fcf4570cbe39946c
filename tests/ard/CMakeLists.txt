cp_add_test(NAME test_ard_diffusion SOURCES test_ard_diffusion.c LABELS validation TIMEOUT 300)
cp_add_test(NAME test_ard_advection SOURCES test_ard_advection.c LABELS validation TIMEOUT 300)
cp_add_test(NAME test_ard_conservation SOURCES test_ard_conservation.c LABELS validation TIMEOUT 300)
cp_add_test(NAME test_ard_unit SOURCES test_ard_unit.c LABELS unit TIMEOUT 120)
