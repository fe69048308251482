# The embedding example, built against an installed avhmm (not part of the main build):
#   cmake --install build/native --prefix P --component avhmm
#   cmake -S examples -B build/example -DCMAKE_PREFIX_PATH=P && cmake --build build/example
#   build/example/wav_to_faps models/default.json speech.wav
cmake_minimum_required(VERSION 3.20)
project(avhmm_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(avhmm 0.1 REQUIRED)
add_executable(wav_to_faps wav_to_faps.cc)
target_link_libraries(wav_to_faps PRIVATE avhmm::core)
