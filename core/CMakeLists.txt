# The portable core: numerics only, no OS, file or Emscripten code. Built by both presets.
file(GLOB_RECURSE AVHMM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/*.cc)
add_library(avhmm_core STATIC ${AVHMM_CORE_SOURCES})
add_library(avhmm::core ALIAS avhmm_core)
target_include_directories(avhmm_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(avhmm_core PUBLIC avhmm_eigen avhmm_json)
target_compile_options(avhmm_core PRIVATE -fno-exceptions -Wall -Wextra -Wpedantic)
# The FFT alone gets fast-math: std::complex products otherwise carry NaN/Inf recovery
# code (libc++ in wasm: 2.7x slower MFCC). Its inputs are always finite
# (core/avhmm/frontend/real_fft.h).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/avhmm/frontend/real_fft.cc PROPERTIES COMPILE_OPTIONS -ffast-math)
# The Gaussian-projection kernels promise one rounding sequence (gaussian_projection.h): no
# contraction of a*b+c into FMA behind their back. In wasm it also keeps clang from
# pipelining the products a loop iteration ahead, which made V8 spill: 2.5x slower.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/avhmm/hmm/gaussian_projection.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(EMSCRIPTEN)
  target_compile_options(avhmm_core PUBLIC -msimd128)
endif()
