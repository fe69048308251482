# Benchmarks (never run by make test): every tests/bench/*_bench.cc is one executable
# avhmm_<name>_bench; the scripts beside them run it next to the peers in one invocation.
file(GLOB AVHMM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(source ${AVHMM_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${name})
  add_executable(avhmm_${name}_bench ${source})
  target_link_libraries(avhmm_${name}_bench PRIVATE avhmm::core avhmm_tools_io)
endforeach()
# The inversion benchmark times the literal eq. (7) oracle of the unit tests in the same run.
target_sources(avhmm_inversion_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/inversion/literal_inversion_support.cc)
target_include_directories(avhmm_inversion_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
# The Baum-Welch benchmark reads the peers' files with the peer-comparison tests' readers.
find_package(GTest REQUIRED)
target_sources(avhmm_hmm_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/hmm/hmm_peer_support.cc)
target_include_directories(avhmm_hmm_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
target_compile_definitions(avhmm_hmm_bench PRIVATE AVHMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(avhmm_hmm_bench PRIVATE GTest::gtest)
