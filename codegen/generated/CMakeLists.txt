# CMakeLists.txt: the generated tracker as a static library (hand-written template
#     codegen/api/CMakeLists.txt).
#
# Generated from derivations/ by `python -m codegen` (codegen/generate.py): do not edit.
# Law: exact -- robot slips (Eq. 11), reference does not (Eq. 13); surface shifted by
#     atan(sigma).
# Reaching law: tanh -- paper Eqs. 19/26 (soft switching): -xi |s|^alpha tanh(s) - k s
#     |s|^beta.
# Surfaces: s1 = X_e, s2 = Y_e*c + theta_e + atan(sigma); omega divides by X_e*c + 1.
# Law expressions sha256: 66aaeb482319bf28a33b6a989d2199e8336df3a615d56b95dbfb4976297a9a38
# Recovery expressions sha256:
#     0c687b445b6d464f60d4afc4cbbc91e0d24befc3315a3888df5f43fa5ed8a54f
# Gains sha256: 45d0ad75005f8290cbc7a677d8f5056b038430314be4a520013e086d55178833 from
#     tuning/gains.json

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
