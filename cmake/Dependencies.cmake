# Header-only dependencies shared by the native and the wasm build, found where Debian puts
# them. Emscripten restricts find_* to its sysroot, so the search is told to look outside it;
# /usr/include itself must never reach em++ (its libc headers would shadow the sysroot's),
# hence nlohmann/ is linked into a private include folder.
find_path(AVHMM_EIGEN_DIR Eigen/Core
  PATHS /usr/include/eigen3 /usr/local/include/eigen3
  NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
if(NOT AVHMM_EIGEN_DIR)
  message(FATAL_ERROR "Eigen 3 not found (Debian: apt-get install libeigen3-dev)")
endif()
add_library(avhmm_eigen INTERFACE)
target_include_directories(avhmm_eigen SYSTEM INTERFACE $<BUILD_INTERFACE:${AVHMM_EIGEN_DIR}>)
# Installed, the consumer's own Eigen 3 (the package config finds it).
target_link_libraries(avhmm_eigen INTERFACE $<INSTALL_INTERFACE:Eigen3::Eigen>)

find_path(AVHMM_NLOHMANN_DIR nlohmann/json.hpp
  PATHS /usr/include /usr/local/include
  NO_CMAKE_FIND_ROOT_PATH NO_DEFAULT_PATH)
if(NOT AVHMM_NLOHMANN_DIR)
  message(FATAL_ERROR "nlohmann/json not found (Debian: apt-get install nlohmann-json3-dev)")
endif()
set(AVHMM_PRIVATE_INCLUDE ${CMAKE_BINARY_DIR}/third_party/include)
file(MAKE_DIRECTORY ${AVHMM_PRIVATE_INCLUDE})
if(NOT EXISTS ${AVHMM_PRIVATE_INCLUDE}/nlohmann)
  file(CREATE_LINK ${AVHMM_NLOHMANN_DIR}/nlohmann ${AVHMM_PRIVATE_INCLUDE}/nlohmann SYMBOLIC)
endif()
add_library(avhmm_json INTERFACE)
target_include_directories(avhmm_json SYSTEM INTERFACE $<BUILD_INTERFACE:${AVHMM_PRIVATE_INCLUDE}>)
# The core has no exceptions: parse errors are reported by value, never thrown.
target_compile_definitions(avhmm_json INTERFACE JSON_NOEXCEPTION)
