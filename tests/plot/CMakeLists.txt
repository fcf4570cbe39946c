# The figure scripts (driver/plot/): a synthetic run file in the documented
# layout is written with h5py, plotted, and the PNGs and the reported dominant
# frequency are checked. Python: Debian's /usr/bin/python3 with matplotlib,
# h5py and numpy (the default python3 may lack them).
add_test(NAME test_plot
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.py
                 ${CMAKE_CURRENT_BINARY_DIR}/scratch)
set_tests_properties(test_plot PROPERTIES LABELS unit TIMEOUT 300)
