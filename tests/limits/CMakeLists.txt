# tests/limits: where each method fails and that chemopost refuses or detects it
# (issue 8), and the Stokes-limit time scaling.
cp_add_test(NAME test_stokes_scale SOURCES test_stokes_scale.c LABELS validation LIBS cpdriver
            TIMEOUT 60)
