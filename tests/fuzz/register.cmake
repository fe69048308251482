# Registers the model-loader fuzz run as a ctest test (label fuzz), so `make test` runs it
# for a bounded time. Included by tests/CMakeLists.txt; the fuzz project itself is
# tests/fuzz/CMakeLists.txt, built by the script into build/native/fuzz (clang, not the
# main build's g++), so the main build never waits for it.
set(AVHMM_FUZZ_SECONDS 60 CACHE STRING "Seconds the model-loader fuzz test runs")
add_test(NAME model_loader_fuzz
  COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_model_loader_fuzz.sh ${CMAKE_BINARY_DIR}/fuzz ${AVHMM_FUZZ_SECONDS})
# The first run also compiles the fuzz project (a few minutes on two cores).
set_tests_properties(model_loader_fuzz PROPERTIES LABELS fuzz TIMEOUT 1500)
