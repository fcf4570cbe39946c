# The output layer: checkpoints (binary, checksummed) and the HDF5 run file.
set(CP_OUT_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
cp_add_test(NAME test_output_checkpoint SOURCES test_checkpoint.c LABELS unit LIBS cpdriver
            ARGS ${CP_OUT_SCRATCH}/checkpoint TIMEOUT 300)
