# GoogleTest suite of the core and the tools' I/O: one *_test.cc per unit under test.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB AVHMM_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(avhmm_unit_tests ${AVHMM_UNIT_TEST_SOURCES})
target_include_directories(avhmm_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(avhmm_unit_tests PRIVATE avhmm::core avhmm_tools_io GTest::gtest GTest::gtest_main)
# Tests that use ../shared find it relative to the source tree; they skip when it is absent.
target_compile_definitions(avhmm_unit_tests PRIVATE
  AVHMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AVHMM_CLI_PATH="$<TARGET_FILE:avhmm>")
add_dependencies(avhmm_unit_tests avhmm)
gtest_discover_tests(avhmm_unit_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
