
# The tracker as a static library for any CMake firmware:
#
#   add_subdirectory(path/to/this/folder antislip_smc)   # or set(ASMC_SINGLE ON) first
#   target_link_libraries(my_firmware PRIVATE antislip_smc)
#
# Options (set them before add_subdirectory, or with -D on the command line):
#   ASMC_SINGLE       float instead of double, for a single-precision FPU such as the
#                     Cortex-M4F (default OFF). PUBLIC: your code sees the same asmc_real.
#   ASMC_GC_SECTIONS  -ffunction-sections -fdata-sections on these sources (default ON), so a
#                     final link with -Wl,--gc-sections drops what the firmware does not call
#                     (e.g. CasADi's sparsity and name tables). Add -Wl,--gc-sections to your
#                     executable's link options; it is not forced on you from here.
# Never build with -ffast-math: the NaN/Inf checks rely on IEEE semantics (GCC/Clang builds
# get -fno-fast-math on these sources, after your flags).
cmake_minimum_required(VERSION 3.13)
project(antislip_smc LANGUAGES C)

option(ASMC_SINGLE "antislip_smc: single precision (float) build" OFF)
option(ASMC_GC_SECTIONS "antislip_smc: one section per function and object" ON)

add_library(antislip_smc STATIC antislip_smc.c asmc_casadi.c asmc_estimator.c asmc_estimator_casadi.c
            asmc_slip_model.c asmc_slip_model_casadi.c)
target_include_directories(antislip_smc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(antislip_smc PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
if(ASMC_SINGLE)
  target_compile_definitions(antislip_smc PUBLIC ASMC_SINGLE)
endif()
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(antislip_smc PRIVATE -fno-fast-math)
  if(ASMC_GC_SECTIONS)
    target_compile_options(antislip_smc PRIVATE -ffunction-sections -fdata-sections)
  endif()
endif()
if(NOT MSVC)
  target_link_libraries(antislip_smc PUBLIC m)  # sin, cos, atan2, tanh, pow (libm; newlib on Cortex-M)
endif()
