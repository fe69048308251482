# The libFuzzer targets (the model loader, the .fap reader, the corpus.json reader, the
# session importer), a separate small CMake project because libFuzzer needs clang (the main
# build uses g++). It builds the sources they use with clang, AddressSanitizer,
# UndefinedBehaviorSanitizer and Eigen's bounds checks on (only those: the whole core under
# ASan takes minutes to compile on two cores). run_fuzz.sh configures, builds and runs one;
# the ctest tests "NAME_fuzz" (label fuzz) call it. See README.md beside this file.
cmake_minimum_required(VERSION 3.20)
project(avhmm_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
get_filename_component(AVHMM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

set(AVHMM_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all)
# Asserts and Eigen's range checks stay on (no NDEBUG, no EIGEN_NO_DEBUG): they are
# exactly the out-of-bounds reads the fuzzer is looking for.
add_compile_options(-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link ${AVHMM_SANITIZERS})
add_link_options(${AVHMM_SANITIZERS})

include(${AVHMM_ROOT}/cmake/Dependencies.cmake)
# The loader and what it calls: the model file itself, and the validation and JSON code of
# the areas whose types it stores. A link error here means the loader gained a dependency.
set(core ${AVHMM_ROOT}/core/avhmm)
file(GLOB AVHMM_FUZZ_CORE_SOURCES CONFIGURE_DEPENDS ${core}/model/*.cc ${core}/common/*.cc ${core}/fap/*.cc)
list(APPEND AVHMM_FUZZ_CORE_SOURCES
  ${core}/hmm/gaussian.cc ${core}/hmm/gaussian_projection.cc ${core}/hmm/diagonal_kernels.cc
  ${core}/frontend/mfcc_options.cc ${core}/frontend/normalization.cc ${core}/frontend/feature_projection.cc
  ${core}/frontend/feature_mapping.cc ${core}/frontend/context.cc ${core}/inversion/visual_smoothing.cc
  ${core}/visual/visual_basis.cc ${core}/visual/pca.cc ${core}/visual/fast_ica.cc ${core}/visual/head_normalization.cc)
add_library(avhmm_core STATIC ${AVHMM_FUZZ_CORE_SOURCES})
add_library(avhmm::core ALIAS avhmm_core)
target_include_directories(avhmm_core PUBLIC ${AVHMM_ROOT}/core)
target_link_libraries(avhmm_core PUBLIC avhmm_eigen avhmm_json)
target_compile_options(avhmm_core PRIVATE -fno-exceptions)

add_executable(model_loader_fuzz model_loader_fuzz.cc)
target_link_libraries(model_loader_fuzz PRIVATE avhmm::core)
target_compile_options(model_loader_fuzz PRIVATE -fno-exceptions)
target_link_options(model_loader_fuzz PRIVATE -fsanitize=fuzzer)

# Writes the seed corpus: valid models of every kind the format has.
add_executable(model_seed_corpus model_seed_corpus.cc)
target_include_directories(model_seed_corpus PRIVATE ${AVHMM_ROOT}/tests/unit/model)
target_link_libraries(model_seed_corpus PRIVATE avhmm::core)

# The .fap reader: core only.
add_executable(fap_reader_fuzz fap_reader_fuzz.cc)
target_link_libraries(fap_reader_fuzz PRIVATE avhmm::core)
target_compile_options(fap_reader_fuzz PRIVATE -fno-exceptions)
target_link_options(fap_reader_fuzz PRIVATE -fsanitize=fuzzer)

# The corpus.json reader and the session importer are the tools' (file formats), with the core
# code the importer runs (take_to_corpus and what it calls). libsndfile reads the audio.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SOXR REQUIRED IMPORTED_TARGET soxr)
add_library(avhmm_fuzz_take STATIC
  ${core}/training/take_corpus.cc ${core}/training/frame_resampling.cc ${core}/training/face_mesh_marks.cc
  ${core}/training/ibug68_layout.cc ${core}/training/training_corpus.cc ${core}/frontend/bandlimited_resampling.cc
  ${core}/frontend/rate_doubler.cc ${core}/frontend/mfcc.cc ${core}/frontend/real_fft.cc ${core}/frontend/frame_energy.cc)
target_link_libraries(avhmm_fuzz_take PUBLIC avhmm::core)
target_compile_options(avhmm_fuzz_take PRIVATE -fno-exceptions)
set(tools ${AVHMM_ROOT}/tools/avhmm)
add_library(avhmm_fuzz_tools STATIC
  ${tools}/corpus/corpus.cc ${tools}/corpus/import_session.cc ${tools}/corpus/import_landmarks68.cc ${tools}/corpus/import_common.cc
  ${tools}/io/atomic_file.cc ${tools}/io/audio_file.cc ${tools}/io/csv_table.cc)
target_include_directories(avhmm_fuzz_tools PUBLIC ${AVHMM_ROOT}/tools)
target_link_libraries(avhmm_fuzz_tools PUBLIC avhmm_fuzz_take PkgConfig::SNDFILE PkgConfig::SOXR)
foreach(name corpus_json session_zip)
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_link_libraries(${name}_fuzz PRIVATE avhmm_fuzz_tools)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
