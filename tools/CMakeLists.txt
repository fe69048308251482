# The native `avhmm` CLI: one binary, one subcommand per file in tools/avhmm/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SOXR REQUIRED IMPORTED_TARGET soxr)
pkg_check_modules(ESPEAK REQUIRED IMPORTED_TARGET espeak-ng)  # corpus synth: speech + phone timing
find_path(AVHMM_CLI11_DIR CLI/CLI.hpp PATHS /usr/include /usr/local/include)
if(NOT AVHMM_CLI11_DIR)
  message(FATAL_ERROR "CLI11 not found (Debian: apt-get install libcli11-dev)")
endif()
find_package(Threads REQUIRED)
# Mark tracking from video (avhmm/tracking/): Debian's OpenCV core, imgproc and videoio
# (libopencv-{core,imgproc,videoio}-dev ship no CMake config, so headers and libraries are
# found directly). Only the tools link it; the wasm build never sees it.
find_path(AVHMM_OPENCV_INCLUDE_DIR opencv2/videoio.hpp PATH_SUFFIXES opencv4)
find_library(AVHMM_OPENCV_CORE opencv_core)
find_library(AVHMM_OPENCV_IMGPROC opencv_imgproc)
find_library(AVHMM_OPENCV_VIDEOIO opencv_videoio)
if(NOT AVHMM_OPENCV_INCLUDE_DIR OR NOT AVHMM_OPENCV_CORE OR NOT AVHMM_OPENCV_IMGPROC OR NOT AVHMM_OPENCV_VIDEOIO)
  message(FATAL_ERROR "OpenCV not found (Debian: apt-get install libopencv-core-dev libopencv-imgproc-dev libopencv-videoio-dev)")
endif()

# The tools' library: file I/O (io/), corpora (corpus/) and anything else in a subfolder
# of tools/avhmm/; shared by the CLI, the tests and the benchmarks.
file(GLOB_RECURSE AVHMM_TOOLS_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/*/*.cc)
add_library(avhmm_tools_io STATIC ${AVHMM_TOOLS_IO_SOURCES})
target_include_directories(avhmm_tools_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${AVHMM_CLI11_DIR})
target_link_libraries(avhmm_tools_io PUBLIC avhmm::core avhmm_json PkgConfig::SNDFILE PkgConfig::SOXR PkgConfig::ESPEAK Threads::Threads)
target_include_directories(avhmm_tools_io SYSTEM PUBLIC ${AVHMM_OPENCV_INCLUDE_DIR})
target_link_libraries(avhmm_tools_io PUBLIC ${AVHMM_OPENCV_VIDEOIO} ${AVHMM_OPENCV_IMGPROC} ${AVHMM_OPENCV_CORE})
target_compile_options(avhmm_tools_io PRIVATE -Wall -Wextra)

file(GLOB AVHMM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/*.cc)
add_executable(avhmm ${AVHMM_CLI_SOURCES})
target_include_directories(avhmm PRIVATE ${AVHMM_CLI11_DIR})
target_link_libraries(avhmm PRIVATE avhmm_tools_io)
target_compile_definitions(avhmm PRIVATE AVHMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(avhmm PRIVATE -Wall -Wextra)
