# A tiny project that uses an installed dyad through find_package(dyad). With
# -DDYAD_CONSUMER_SOURCE=FILE it builds that file instead of main.cpp (the README's
# library program, extracted by run.cmake).
cmake_minimum_required(VERSION 3.22)
project(dyad_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(dyad REQUIRED)
if(NOT DYAD_CONSUMER_SOURCE)
  set(DYAD_CONSUMER_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
endif()
add_executable(consumer ${DYAD_CONSUMER_SOURCE})
target_link_libraries(consumer PRIVATE dyad::dynamics)
