find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per library, sources mirroring the library's modules.
file(GLOB_RECURSE FURROW_ENGINE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*_test.cc)
add_executable(engine_tests ${FURROW_ENGINE_TESTS})
# Tests may reach private headers (engine/src/...) to check internals.
target_include_directories(engine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_tests PRIVATE furrow_engine GTest::gtest_main)
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60)

file(GLOB_RECURSE FURROW_API_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/api/*_test.cc)
if(FURROW_API_TESTS)
  add_executable(api_tests ${FURROW_API_TESTS})
  target_include_directories(api_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(api_tests PRIVATE furrow_api GTest::gtest_main)
  target_compile_definitions(api_tests PRIVATE
    FURROW_CLI="$<TARGET_FILE:furrow>"
    FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(api_tests furrow)
  gtest_discover_tests(api_tests DISCOVERY_TIMEOUT 60)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB FURROW_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc)
  if(FURROW_BENCH_SOURCES)
    add_executable(furrow_bench ${FURROW_BENCH_SOURCES})
    target_include_directories(furrow_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(furrow_bench PRIVATE furrow_engine benchmark::benchmark_main)
  endif()
endif()
