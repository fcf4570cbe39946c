cp_add_test(NAME test_step_mm SOURCES test_step_mm.c scene.c LABELS validation)
cp_add_test(NAME test_step_flow SOURCES test_step_flow.c scene.c LABELS validation)
cp_add_test(NAME test_step_threads SOURCES test_step_threads.c scene.c LABELS unit)
cp_add_test(NAME test_step_checkerboard SOURCES test_step_checkerboard.c scene.c LABELS validation)
