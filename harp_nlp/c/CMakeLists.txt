# The harp_nlp C library as a CMake target (docs/guide/c-library.md): harp_payload, a static
# library of harp_payload.c with harp_payload.h on its interface, built with the flags of
# harp_nlp's own build whatever CMAKE_BUILD_TYPE is (-O3 -fno-math-errno -fno-trapping-math:
# without the last two it runs at half speed; never -ffast-math, which the library refuses).
#
# This folder is harp_nlp.c_include() (the package ships this file beside the two sources), so
#   add_subdirectory(${HARP_C_INCLUDE} harp_payload)     # then link harp_payload::harp_payload
# or install it and find it:
#   cmake -S "$(python -c 'import harp_nlp; print(harp_nlp.c_include())')" -B build/harp_payload
#   cmake --build build/harp_payload && cmake --install build/harp_payload --prefix PREFIX
#   find_package(harp_payload CONFIG REQUIRED)            # with CMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.13)
project(harp_payload VERSION 0.1.0 LANGUAGES C)   # harp_nlp's version (tests/test_clib.py)
include(GNUInstallDirs)

add_library(harp_payload STATIC harp_payload.c)
add_library(harp_payload::harp_payload ALIAS harp_payload)
set_target_properties(harp_payload PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                      POSITION_INDEPENDENT_CODE ON PUBLIC_HEADER harp_payload.h)
target_include_directories(harp_payload PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# after CMAKE_C_FLAGS_<CONFIG> on the command line, so these win (the last -O counts)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(harp_payload PRIVATE -O3 -fno-math-errno -fno-trapping-math)
endif()
if(NOT WIN32)
  target_link_libraries(harp_payload PUBLIC m)
endif()

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR OR HARP_PAYLOAD_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS harp_payload EXPORT harp_payloadTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT harp_payloadTargets NAMESPACE harp_payload:: FILE harp_payloadConfig.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/harp_payload)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/harp_payloadConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/harp_payloadConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/harp_payload)
endif()
