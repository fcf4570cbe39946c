# The figure scripts (driver/plot/): a synthetic run file in the documented
# layout is written with h5py, plotted, and the PNGs and the reported dominant
# frequency are checked. Python: Debian's /usr/bin/python3 with matplotlib,
# h5py and numpy (the default python3 may lack them).
add_test(NAME test_plot
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.py
                 ${CMAKE_CURRENT_BINARY_DIR}/scratch)
set_tests_properties(test_plot PROPERTIES LABELS unit TIMEOUT 300)

# the same script on a run file written by the C output layer (fixture of
# tests/output): the reader follows what the C code writes, not only the README
# (tests/output/CMakeLists.txt: CP_OUT_SCRATCH/run/run.h5, fixture cp_output_runfile)
add_test(NAME test_plot_runfile
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.py --runfile
                 ${CMAKE_BINARY_DIR}/tests/output/scratch/run/run.h5
                 ${CMAKE_CURRENT_BINARY_DIR}/scratch_runfile)
set_tests_properties(test_plot_runfile PROPERTIES LABELS unit TIMEOUT 300
                     FIXTURES_REQUIRED cp_output_runfile)
