add_subdirectory(unit)
add_subdirectory(bench)
include(fuzz/register.cmake)
# C++ embedders: find_package(avhmm) against an install prefix, examples/ built and run.
add_test(NAME find_package_example
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run_find_package.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:avhmm>)
set_tests_properties(find_package_example PROPERTIES LABELS install TIMEOUT 600)
