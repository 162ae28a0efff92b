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

# Sanitizer builds (deploy/run-sanitizers.sh): FURROW_SANITIZE is a -fsanitize= list applied to
# every target, e.g. "address,undefined" or "thread". FURROW_FUZZ (clang only) adds the libFuzzer
# targets in tests/fuzz and instruments all code for coverage feedback.
set(FURROW_SANITIZE "" CACHE STRING "-fsanitize= list for every target (address,undefined | thread)")
if(FURROW_SANITIZE)
  # -O1 with line tables only (after the build type's -O3, so it wins): reports keep file:line
  # stacks and the cold compile stays short; full -g over the Boost and Fast DDS headers is slow.
  add_compile_options(-fsanitize=${FURROW_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all -O1 $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  add_link_options(-fsanitize=${FURROW_SANITIZE})
endif()
option(FURROW_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(FURROW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FURROW_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Boost 1.74 REQUIRED)
# Boost 1.74 headers that Boost.Geometry pulls in announce their own deprecation; keep logs clean.
add_compile_definitions(BOOST_ALLOW_DEPRECATED_HEADERS)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PROJ REQUIRED CONFIG)
# Field files in (Shapefile, KML/KMZ, GeoPackage: api/src/field_files.cc).
find_package(GDAL 3.6 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED CONFIG)
# Zips in (field files) and out (the ISOXML export's TASKDATA/TASKDATA.XML). Through pkg-config:
# Debian 12's libzip CMake package refuses to load without the zipcmp, zipmerge and ziptool
# programs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip>=1.7)

add_subdirectory(engine)
add_subdirectory(storage)
add_subdirectory(api)
if(EXISTS ${PROJECT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
add_subdirectory(server)

option(FURROW_BUILD_TESTS "Build tests and benchmarks" ON)
if(FURROW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
