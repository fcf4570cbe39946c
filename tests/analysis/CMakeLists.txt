# driver/analysis: spectra (FFTW) and mode classification; synthetic signals only.
cp_add_test(NAME test_analysis_spectrum SOURCES test_spectrum.c LABELS unit LIBS cpdriver)
cp_add_test(NAME test_analysis_classify SOURCES test_classify.c LABELS unit LIBS cpdriver
            ARGS ${CMAKE_SOURCE_DIR}/driver/CLASSIFY.md)
