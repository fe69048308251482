# avhmm: speech-driven MPEG-4 face animation by inversion of a joint audio-visual HMM.
# One tree, two presets: `native` (core, CLI, GoogleTest) and `wasm` (core + embind module).
cmake_minimum_required(VERSION 3.20)
# The version lives in core/avhmm/version.h alone; the project (and the installed package's
# version file) read it from there, and a wasm test checks package.json against it.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/core/avhmm/version.h AVHMM_VERSION_LINE REGEX "kVersion = \"[0-9]+\\.[0-9]+\\.[0-9]+\"")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" AVHMM_VERSION "${AVHMM_VERSION_LINE}")
if(NOT AVHMM_VERSION)
  message(FATAL_ERROR "core/avhmm/version.h: no kVersion = \"X.Y.Z\" line")
endif()
project(avhmm VERSION ${AVHMM_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Release keeps our own asserts (internal invariants are cheap); Eigen's per-coefficient
# range checks are not cheap, so they are off everywhere.
set(CMAKE_CXX_FLAGS_RELEASE "-O3")
add_compile_definitions(EIGEN_NO_DEBUG)

option(AVHMM_BUILD_TESTS "Build the GoogleTest suite (native only)" ON)

include(cmake/Dependencies.cmake)

add_subdirectory(core)
if(EMSCRIPTEN)
  add_subdirectory(wasm)
else()
  add_subdirectory(tools)
  if(AVHMM_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()
