# The driver: the only code that reads configs and writes files.
# cpdriver is every driver/*.c except the program's own files (main.c, cmd_*.c).
file(GLOB CP_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(FILTER CP_DRIVER_SOURCES EXCLUDE REGEX "/(main|cmd_[a-z_]+)\\.c$")
add_library(cpdriver STATIC ${CP_DRIVER_SOURCES})
target_include_directories(cpdriver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${INIH_INCLUDE_DIR} ${FFTW_INCLUDE_DIR})
# HDF5 (run files) is private to the driver's sources: callers see no HDF5 types.
target_include_directories(cpdriver PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(cpdriver PRIVATE ${HDF5_C_DEFINITIONS}
  CP_VERSION_STRING="${PROJECT_VERSION}")
# FFTW (double, fftw3): spectra in analysis.c
# zlib: the checkpoint's CRC-32 (checkpoint.c; HDF5 links it too)
target_link_libraries(cpdriver PUBLIC cpkernels ${INIH_LIBRARY} ${FFTW_LIBRARY} ${HDF5_LIBRARIES}
  ZLIB::ZLIB m)
# where the tests find the shipped scenarios
set(CP_SCENARIO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenarios CACHE INTERNAL "")

# the program: build/<x>/chemopost
add_executable(chemopost main.c cmd_common.c cmd_info.c cmd_plot.c cmd_rft.c cmd_run.c)
target_link_libraries(chemopost PRIVATE cpdriver)
target_compile_definitions(chemopost PRIVATE CP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CP_VERSION_STRING="${PROJECT_VERSION}")
set_target_properties(chemopost PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# MPI (CP_MPI, top-level CMakeLists.txt): only sweep_mpi.c talks to it
if(CP_MPI_ENABLED)
  target_link_libraries(cpdriver PUBLIC MPI::MPI_C)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/sweep_mpi.c PROPERTIES
    COMPILE_DEFINITIONS CP_MPI=1)
endif()
