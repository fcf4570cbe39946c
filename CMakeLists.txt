cmake_minimum_required(VERSION 3.18)
project(chemopost VERSION 0.1 LANGUAGES C)

# ---- options ---------------------------------------------------------------
set(CP_REAL "double" CACHE STRING "storage precision of populations and fields: double or float")
set_property(CACHE CP_REAL PROPERTY STRINGS double float)
option(CP_NATIVE "compile for this machine (-march=native)" ON)
set(CP_MPI "AUTO" CACHE STRING "MPI sweeps (mpirun -np N chemopost sweep): AUTO = on when MPI is found, ON, OFF")
set_property(CACHE CP_MPI PROPERTY STRINGS AUTO ON OFF)
if(NOT CP_REAL STREQUAL "double" AND NOT CP_REAL STREQUAL "float")
  message(FATAL_ERROR "CP_REAL must be 'double' or 'float', not '${CP_REAL}'")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Release, Debug, RelWithDebInfo or Asan" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG")
# Asan: address + undefined behaviour sanitizers, for the test suite in CI.
set(CMAKE_C_FLAGS_ASAN "-O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer")
set(CMAKE_EXE_LINKER_FLAGS_ASAN "-fsanitize=address,undefined")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# ISO C mode turns FMA contraction off; the kernels want it (fused multiply-add
# is also more accurate). Bitwise 1-vs-2-thread equality is unaffected.
add_compile_options(-ffp-contract=fast)
add_compile_definitions(_XOPEN_SOURCE=700) # POSIX 2008 + M_PI
if(CP_NATIVE)
  add_compile_options(-march=native)
endif()
if(CP_REAL STREQUAL "float")
  add_compile_definitions(CP_REAL_FLOAT=1)
endif()

# ---- dependencies: each missing one names the Debian package ----------------
find_package(OpenMP REQUIRED COMPONENTS C)

find_path(FFTW_INCLUDE_DIR fftw3.h)
find_library(FFTW_LIBRARY fftw3)
if(NOT FFTW_INCLUDE_DIR OR NOT FFTW_LIBRARY)
  message(FATAL_ERROR "FFTW 3 not found: install the Debian package libfftw3-dev (apt-get install libfftw3-dev)")
endif()

find_path(INIH_INCLUDE_DIR ini.h)
find_library(INIH_LIBRARY inih)
if(NOT INIH_INCLUDE_DIR OR NOT INIH_LIBRARY)
  message(FATAL_ERROR "inih not found: install the Debian package libinih-dev (apt-get install libinih-dev)")
endif()

find_package(HDF5 QUIET COMPONENTS C)
if(NOT HDF5_FOUND)
  message(FATAL_ERROR "HDF5 (C library) not found: install the Debian package libhdf5-dev (apt-get install libhdf5-dev)")
endif()

find_package(ZLIB QUIET)
if(NOT ZLIB_FOUND)
  message(FATAL_ERROR "zlib not found: install the Debian package zlib1g-dev (apt-get install zlib1g-dev)")
endif()

# MPI (optional): the sweep's cases over ranks (driver/sweep_mpi.c)
set(CP_MPI_ENABLED OFF)
if(NOT CP_MPI STREQUAL "OFF")
  find_package(MPI QUIET COMPONENTS C)
  if(MPI_C_FOUND)
    set(CP_MPI_ENABLED ON)
  elseif(CP_MPI STREQUAL "ON")
    message(FATAL_ERROR "CP_MPI=ON but MPI was not found: install the Debian packages libopenmpi-dev openmpi-bin (apt-get install libopenmpi-dev openmpi-bin), or configure with -DCP_MPI=OFF")
  endif()
endif()
if(CP_MPI_ENABLED)
  find_program(CP_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
endif()

find_program(CP_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CP_PYTHON)
  find_program(CP_PYTHON NAMES python3)
endif()

message(STATUS "chemopost: CP_REAL=${CP_REAL} CP_NATIVE=${CP_NATIVE} MPI=${CP_MPI_ENABLED} build type ${CMAKE_BUILD_TYPE}")

# ---- kernels: no I/O, libc + libm + OpenMP only ------------------------------
file(GLOB CP_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.c)
add_library(cpkernels STATIC ${CP_KERNEL_SOURCES})
target_include_directories(cpkernels PUBLIC ${CMAKE_SOURCE_DIR}/kernels)
target_link_libraries(cpkernels PUBLIC OpenMP::OpenMP_C m)
# The kernels never read errno: without it sqrt is one instruction (no call
# path for negative arguments) and can be vectorised. sqrt is correctly
# rounded either way, so results do not change.
target_compile_options(cpkernels PRIVATE -fno-math-errno)
# The sweeps copy rows of 40-64 values into an L1 buffer; as memcpy calls those
# short copies cost more than the collision (measured: 17 % of a sweep).
set_source_files_properties(${CMAKE_SOURCE_DIR}/kernels/lbm.c PROPERTIES
  COMPILE_OPTIONS "$<$<C_COMPILER_ID:GNU>:-fno-tree-loop-distribute-patterns>")
# The FTCS sweep computes a face flux once and reuses it, or (threads beyond
# its scratch) computes it on both sides; the two must agree bitwise, which
# FMA contraction breaks (a*b+c fused on one side, not the other). The sweep
# is memory-bound, so contraction buys nothing there.
set_source_files_properties(${CMAKE_SOURCE_DIR}/kernels/ard.c PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off")

# ---- benchmark harness -------------------------------------------------------
file(GLOB CP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.c)
add_executable(bench ${CP_BENCH_SOURCES})
target_link_libraries(bench PRIVATE cpkernels)
target_compile_definitions(bench PRIVATE
  CP_BUILD_FLAGS="${CMAKE_C_FLAGS_RELEASE} $<$<BOOL:${CP_NATIVE}>:-march=native>"
  CP_COMPILER="${CMAKE_C_COMPILER_ID} ${CMAKE_C_COMPILER_VERSION}")

# ---- driver (reads configs, writes files, links HDF5/FFTW/inih) -------------
if(EXISTS ${CMAKE_SOURCE_DIR}/driver/CMakeLists.txt)
  add_subdirectory(driver)
  # the whole-step cases (bench_step.c) build their scenes from the shipped
  # scenario files with the driver's conversion
  target_link_libraries(bench PRIVATE cpdriver)
  target_compile_definitions(bench PRIVATE CP_SCENARIO_DIR="${CP_SCENARIO_DIR}")
endif()

# ---- tests -------------------------------------------------------------------
enable_testing()
add_subdirectory(tests)
