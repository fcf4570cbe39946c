cp_add_test(NAME test_rft_band SOURCES test_rft_band.c LABELS unit TIMEOUT 60)
cp_add_test(NAME test_rft_grid SOURCES test_rft_grid.c LABELS unit TIMEOUT 60)
cp_add_test(NAME test_rft_mode SOURCES test_rft_mode.c LABELS validation TIMEOUT 120)
cp_add_test(NAME test_rft_load SOURCES test_rft_load.c LABELS validation TIMEOUT 120)
cp_add_test(NAME test_rft_shear SOURCES test_rft_shear.c LABELS validation TIMEOUT 120)
cp_add_test(NAME test_rft_unstable SOURCES test_rft_unstable.c LABELS unit TIMEOUT 60)
# chemopost rft --map-kappa / --bending-factor: B = F kappa_b applied (issue 18.3)
if(TARGET chemopost AND CP_PYTHON)
  add_test(NAME test_rft_mapping
           COMMAND ${CP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_rft_mapping.py
                   --exe $<TARGET_FILE:chemopost> --src ${CMAKE_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work_mapping)
  set_tests_properties(test_rft_mapping PROPERTIES LABELS unit TIMEOUT 180)
endif()
