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

# The tools' library: file I/O (io/), corpora (corpus/) and anything else in a subfolder
# of tools/avhmm/; shared by the CLI, the tests and the benchmarks.
file(GLOB_RECURSE AVHMM_TOOLS_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/*/*.cc)
add_library(avhmm_tools_io STATIC ${AVHMM_TOOLS_IO_SOURCES})
target_include_directories(avhmm_tools_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${AVHMM_CLI11_DIR})
target_link_libraries(avhmm_tools_io PUBLIC avhmm::core PkgConfig::SNDFILE PkgConfig::SOXR PkgConfig::ESPEAK Threads::Threads)
target_compile_options(avhmm_tools_io PRIVATE -Wall -Wextra)

file(GLOB AVHMM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/avhmm/*.cc)
add_executable(avhmm ${AVHMM_CLI_SOURCES})
target_include_directories(avhmm PRIVATE ${AVHMM_CLI11_DIR})
target_link_libraries(avhmm PRIVATE avhmm_tools_io)
target_compile_options(avhmm PRIVATE -Wall -Wextra)
