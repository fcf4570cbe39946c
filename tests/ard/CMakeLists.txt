cp_add_test(NAME test_ard_diffusion SOURCES test_ard_diffusion.c LABELS validation TIMEOUT 300)
