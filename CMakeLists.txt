cmake_minimum_required(VERSION 3.22)
project(furrow LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 reports false maybe-uninitialized warnings inside Boost.Geometry's envelope code.
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
option(FURROW_WERROR "Treat warnings as errors" ON)
if(FURROW_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Boost 1.74 REQUIRED)
# Boost 1.74 headers that Boost.Geometry pulls in announce their own deprecation; keep logs clean.
add_compile_definitions(BOOST_ALLOW_DEPRECATED_HEADERS)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(engine)
add_subdirectory(api)

option(FURROW_BUILD_TESTS "Build tests and benchmarks" ON)
if(FURROW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
