# Registers each fuzz target's run as a ctest test NAME_fuzz (label fuzz), so `make test`
# runs each for a bounded time. Included by tests/CMakeLists.txt; the fuzz project itself is
# tests/fuzz/CMakeLists.txt, built by run_fuzz.sh into build/native/fuzz (clang, not the
# main build's g++), so the main build never waits for it.
set(AVHMM_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz test runs")
foreach(name model_loader fap_reader corpus_json session_zip)
  add_test(NAME ${name}_fuzz
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_fuzz.sh ${name} ${CMAKE_BINARY_DIR}/fuzz ${AVHMM_FUZZ_SECONDS})
  # The first run also compiles the fuzz project (a few minutes on two cores); the script
  # builds one at a time in that folder.
  set_tests_properties(${name}_fuzz PROPERTIES LABELS fuzz TIMEOUT 1500 RESOURCE_LOCK avhmm_fuzz_build)
endforeach()
