# driver/analysis: spectra (FFTW) and mode classification; synthetic signals only.
cp_add_test(NAME test_analysis_spectrum SOURCES test_spectrum.c LABELS unit LIBS cpdriver)
cp_add_test(NAME test_analysis_classify SOURCES test_classify.c LABELS unit LIBS cpdriver
            ARGS ${CMAKE_SOURCE_DIR}/driver/CLASSIFY.md)
# re-judging stored summaries with the rules: a fixture with known answers
# (same / changed / open rows) and the stored sweeps of docs/ (no decided row
# may disagree with its stored label)
cp_add_test(NAME analysis_reclassify SOURCES reclassify.c LABELS unit LIBS cpdriver
            ARGS --check ${CMAKE_CURRENT_SOURCE_DIR}/reclassify_fixture.csv
                 ${CMAKE_SOURCE_DIR}/docs/fig2a_summary.csv ${CMAKE_SOURCE_DIR}/docs/fig2b_summary.csv
                 ${CMAKE_SOURCE_DIR}/docs/fig4_summary.csv ${CMAKE_SOURCE_DIR}/docs/fig6_summary.csv
                 ${CMAKE_SOURCE_DIR}/docs/fig7a_summary.csv ${CMAKE_SOURCE_DIR}/docs/fig7b_summary.csv
                 ${CMAKE_SOURCE_DIR}/docs/fig8_summary.csv ${CMAKE_SOURCE_DIR}/docs/kappa_fig1_summary.csv
                 ${CMAKE_SOURCE_DIR}/docs/kappa_wall_summary.csv)
