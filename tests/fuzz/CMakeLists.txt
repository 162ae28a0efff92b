# libFuzzer targets (FURROW_FUZZ=ON, clang; the tree is already built with
# -fsanitize=fuzzer-no-link). Each target links libFuzzer's main. Every target also gets a ctest
# test, label `fuzz`, that replays its committed seed corpus once (-runs=0), so the corpus is a
# regression test in the sanitizer build; tests/fuzz/run-fuzzers.sh fuzzes for a bounded time.
set(FURROW_FUZZ_TARGETS fuzz_field_codec fuzz_mission_codec fuzz_plan fuzz_http_handler)
foreach(target ${FURROW_FUZZ_TARGETS})
  add_executable(${target} ${target}.cc)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_test(NAME ${target}_corpus
    COMMAND ${target} -runs=0 -timeout=25 -rss_limit_mb=2048
      ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(${target}_corpus PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
target_link_libraries(fuzz_field_codec PRIVATE furrow_api)
target_link_libraries(fuzz_mission_codec PRIVATE furrow_api)
target_link_libraries(fuzz_plan PRIVATE furrow_api)
target_link_libraries(fuzz_http_handler PRIVATE furrow_server furrow_api furrow_storage)
