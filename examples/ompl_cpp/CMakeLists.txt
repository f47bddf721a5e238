# OMPL's RRT-Connect in C++ with harp_nlp's C library as the state validity checker
# (docs/guide/c-library.md). Debian: apt-get install libompl-dev cmake g++
#
#   cmake -S examples/ompl_cpp -B build/ompl_cpp && cmake --build build/ompl_cpp
#   python examples/ompl_cpp/write_problem.py > problem.txt && build/ompl_cpp/harp_ompl problem.txt
#
# The C library is found through the installed harp_nlp (harp_nlp.c_include()), or given with
# -DHARP_C_INCLUDE=/path/to/folder (vendored: harp_payload.h, harp_payload.c and their
# CMakeLists.txt, the three files of that folder).
cmake_minimum_required(VERSION 3.13)
project(harp_ompl C CXX)

set(CMAKE_C_STANDARD 99)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(ompl REQUIRED)

if(NOT HARP_C_INCLUDE)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import harp_nlp; print(harp_nlp.c_include())"
                  OUTPUT_VARIABLE HARP_C_INCLUDE OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE found)
  if(NOT found EQUAL 0)
    message(FATAL_ERROR "harp_nlp is not importable: pass -DHARP_C_INCLUDE=<folder of harp_payload.h>")
  endif()
endif()
message(STATUS "harp_payload.h from ${HARP_C_INCLUDE}")

# the library's own CMakeLists.txt (in that folder): the harp_payload target, with its flags
add_subdirectory(${HARP_C_INCLUDE} ${CMAKE_CURRENT_BINARY_DIR}/harp_payload)

# libompl itself (it links its own Boost libraries): Debian's omplConfig.cmake also lists
# libboost_serialization.so, which only libboost-serialization-dev provides, and this
# program calls no Boost library itself
list(GET OMPL_LIBRARIES 0 OMPL_LIBRARY)
add_executable(harp_ompl main.cpp)
target_include_directories(harp_ompl PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(harp_ompl PRIVATE harp_payload::harp_payload ${OMPL_LIBRARY})
