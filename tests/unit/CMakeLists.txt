# GoogleTest suites: one executable per folder (common, frontend, hmm, …), so that a unit
# under construction cannot stop the others' tests from building.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB AVHMM_UNIT_AREAS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area_dir ${AVHMM_UNIT_AREAS})
  if(NOT IS_DIRECTORY ${area_dir})
    continue()
  endif()
  get_filename_component(area ${area_dir} NAME)
  file(GLOB sources CONFIGURE_DEPENDS ${area_dir}/*_test.cc ${area_dir}/*_support.cc)
  if(NOT sources)
    continue()
  endif()
  set(target avhmm_${area}_tests)
  add_executable(${target} ${sources})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE avhmm::core avhmm_tools_io GTest::gtest GTest::gtest_main)
  # Tests that use ../shared find it relative to the source tree; they skip when it is absent.
  target_compile_definitions(${target} PRIVATE
    AVHMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AVHMM_CLI_PATH="$<TARGET_FILE:avhmm>")
  add_dependencies(${target} avhmm)
  gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${area})
endforeach()
