# The portable core: numerics only, no OS, file or Emscripten code. Built by both presets.
file(GLOB_RECURSE AVHMM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/*.cc)
add_library(avhmm_core STATIC ${AVHMM_CORE_SOURCES})
add_library(avhmm::core ALIAS avhmm_core)
target_include_directories(avhmm_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
# Eigen is in the API; the JSON parser is not: linked privately (and for the build tree
# only), so that an embedder inherits neither its include path nor JSON_NOEXCEPTION.
# Targets that include <nlohmann/json.hpp> themselves link avhmm_json.
target_link_libraries(avhmm_core PUBLIC avhmm_eigen PRIVATE $<BUILD_INTERFACE:avhmm_json>)
target_compile_options(avhmm_core PRIVATE -fno-exceptions -Wall -Wextra -Wpedantic)
# The Gaussian-projection, diagonal and outer-product kernels promise one rounding sequence (gaussian_projection.h): no
# contraction of a*b+c into FMA behind their back. In wasm it also keeps clang from
# pipelining the products a loop iteration ahead, which made V8 spill: 2.5x slower.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/avhmm/hmm/gaussian_projection.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/hmm/diagonal_kernels.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/hmm/outer_product_kernel.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(EMSCRIPTEN)
  target_compile_options(avhmm_core PUBLIC -msimd128)
endif()

# The public line: the umbrella avhmm/avhmm.h and the headers it includes, transitively.
# Only these are installed; the rest (SIMD kernels, the JSON readers, training, the model
# file's sections) are internals an embedder never sees. A header added to an include of
# one of these must be added here too: tests/install/run_find_package.sh checks that every
# installed header compiles on its own from the install prefix and that no kernel or
# nlohmann header is among them.
set(AVHMM_PUBLIC_HEADERS
  avhmm.h
  version.h
  common/option_fields.h
  common/result.h
  engine/lip_sync_engine.h
  engine/offline_lip_sync.h
  fap/blendshapes.h
  fap/fap_mapping.h
  fap/fap_table.h
  fap/fap_values.h
  fap/fapu.h
  fap/mouth_shape.h
  fap/visemes.h
  frontend/context.h
  frontend/feature_mapping.h
  frontend/feature_projection.h
  frontend/mfcc.h
  frontend/mfcc_options.h
  frontend/normalization.h
  frontend/rate_doubler.h
  frontend/real_fft.h
  hmm/forward_backward.h
  hmm/gaussian_projection.h
  hmm/gmm_hmm.h
  inversion/baselines.h
  inversion/conditional_model.h
  inversion/expectation.h
  inversion/invert_batch.h
  inversion/streaming_inverter.h
  inversion/trajectory.h
  model/model.h
  pipeline/audio_features.h
  visual/fast_ica.h
  visual/head_normalization.h
  visual/visual_basis.h)

# Installed for C++ embedders (`find_package(avhmm)`, target avhmm::core; examples/):
# `cmake --install build/native --prefix P --component avhmm`. The package's config finds
# Eigen 3 (its headers are in the core's API); the JSON parser stays inside the library.
if(NOT EMSCRIPTEN)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  set_target_properties(avhmm_core PROPERTIES EXPORT_NAME core)
  install(TARGETS avhmm_core avhmm_eigen EXPORT avhmmTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT avhmm)
  foreach(header ${AVHMM_PUBLIC_HEADERS})
    get_filename_component(folder ${header} DIRECTORY)
    install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/${header}
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/avhmm/${folder} COMPONENT avhmm)
  endforeach()
  set(AVHMM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/avhmm)
  install(EXPORT avhmmTargets NAMESPACE avhmm:: DESTINATION ${AVHMM_CMAKE_DIR} COMPONENT avhmm)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/avhmmConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/avhmmConfig.cmake INSTALL_DESTINATION ${AVHMM_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/avhmmConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/avhmmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/avhmmConfigVersion.cmake
    DESTINATION ${AVHMM_CMAKE_DIR} COMPONENT avhmm)
endif()
