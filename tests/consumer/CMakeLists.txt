# A tiny project that uses an installed dyad through find_package(dyad).
cmake_minimum_required(VERSION 3.22)
project(dyad_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(dyad REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dyad::dynamics)
