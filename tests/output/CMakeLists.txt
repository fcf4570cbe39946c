# The output layer: checkpoints (binary, checksummed) and the HDF5 run file.
set(CP_OUT_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
cp_add_test(NAME test_output_checkpoint SOURCES test_checkpoint.c LABELS unit LIBS cpdriver
            ARGS ${CP_OUT_SCRATCH}/checkpoint TIMEOUT 300)

# the run file: written by a C test, read back with h5py (layout as documented)
cp_add_test(NAME test_output_write SOURCES test_output.c LABELS unit LIBS cpdriver
            ARGS ${CP_OUT_SCRATCH}/run)
set_tests_properties(test_output_write PROPERTIES FIXTURES_SETUP cp_output_runfile)
add_test(NAME test_output_layout
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layout.py
                 ${CP_OUT_SCRATCH}/run/run.h5)
set_tests_properties(test_output_layout PROPERTIES LABELS unit
                     FIXTURES_REQUIRED cp_output_runfile TIMEOUT 120)

# SIGKILL a writer of the run file at random moments; the HDF5 C API is
# linked directly here to read the killed file without the output layer
cp_add_test(NAME test_output_kill SOURCES test_output_kill.c LABELS unit LIBS cpdriver
            ARGS ${CP_OUT_SCRATCH}/kill TIMEOUT 300)
target_include_directories(test_output_kill PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(test_output_kill PRIVATE ${HDF5_C_DEFINITIONS})
