find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per library, sources mirroring the library's modules. Each binary's tests carry
# its library's name as ctest label (web_dashboard: "browser"), so that the sanitizer stages
# (deploy/run-sanitizers.sh) select binaries with `ctest -L`.
file(GLOB_RECURSE FURROW_ENGINE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*_test.cc)
list(FILTER FURROW_ENGINE_TESTS EXCLUDE REGEX "drivable_property_test\\.cc$")
add_executable(engine_tests ${FURROW_ENGINE_TESTS})
# Tests may reach private headers (engine/src/...) to check internals.
target_include_directories(engine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_tests PRIVATE furrow_engine GTest::gtest_main)
# OMPL (libompl-dev) is the reference the Dubins curves are tested against; only dubins_test.cc
# includes it (its include list also names /usr/include, which breaks include_next, so only its
# own directory, as a system one).
find_package(ompl REQUIRED)
list(GET OMPL_LIBRARIES 0 FURROW_OMPL_LIBRARY)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/engine/dubins_test.cc PROPERTIES
  COMPILE_OPTIONS "-isystem;${OMPL_INCLUDE_DIR}")
target_link_libraries(engine_tests PRIVATE ${FURROW_OMPL_LIBRARY})
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine)

# The drivable property test plans and simulates 200 fields (minutes under a sanitizer, whose
# engine coverage the other engine tests give): its own binary and label, in the Release run only.
set(FURROW_DRIVABLE_TEST ${CMAKE_CURRENT_SOURCE_DIR}/engine/drivable_property_test.cc)
add_executable(drivable_tests ${FURROW_DRIVABLE_TEST})
target_include_directories(drivable_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(drivable_tests PRIVATE furrow_engine GTest::gtest_main)
gtest_discover_tests(drivable_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS drivable)

file(GLOB_RECURSE FURROW_API_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/api/*_test.cc)
if(FURROW_API_TESTS)
  add_executable(api_tests ${FURROW_API_TESTS})
  target_include_directories(api_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # GDAL writes the field files the import tests read (support/field_file_writer.h); libzip: the
  # ISOXML export test reads its archive back.
  target_link_libraries(api_tests PRIVATE furrow_api GDAL::GDAL PkgConfig::LIBZIP
    GTest::gtest_main)
  target_compile_definitions(api_tests PRIVATE
    FURROW_CLI="$<TARGET_FILE:furrow>"
    FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(api_tests furrow)
  gtest_discover_tests(api_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS api)
endif()

file(GLOB_RECURSE FURROW_STORAGE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/storage/*_test.cc)
if(FURROW_STORAGE_TESTS)
  add_executable(storage_tests ${FURROW_STORAGE_TESTS})
  target_include_directories(storage_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(storage_tests PRIVATE furrow_storage SQLite::SQLite3 GTest::gtest_main)
  gtest_discover_tests(storage_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS storage)
endif()

# The contract check: the server tests' HTTP client records every response it receives
# (tests/support/contract_log.h) in contract-responses/, and contract_check validates them
# against the OpenAPI document furrowd serves (tests/contract/validate_responses.mjs; ajv pinned
# in tests/contract/package-lock.json, installed by `npm ci --prefix tests/contract`). As a ctest
# fixture: any run of server tests starts with contract_log_reset and ends with contract_check.
find_program(FURROW_NODE node)
set(FURROW_CONTRACT_LOG_DIR ${CMAKE_CURRENT_BINARY_DIR}/contract-responses)
set(FURROW_CONTRACT_PROPERTIES)
if(FURROW_NODE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/contract/node_modules/ajv
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/contract/node_modules/ajv-formats)
  set(FURROW_CONTRACT_PROPERTIES
    ENVIRONMENT FURROW_CONTRACT_LOG=${FURROW_CONTRACT_LOG_DIR} FIXTURES_REQUIRED furrow_contract)
else()
  message(STATUS "contract_check not registered: it needs node and `npm ci --prefix tests/contract`")
endif()

# furrowd as a real process on an ephemeral loopback port, driven by a real HTTP client.
file(GLOB_RECURSE FURROW_SERVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/*_test.cc)
if(FURROW_SERVER_TESTS)
  # tests/support: a blocking HTTP client and a furrowd child process, for every server test.
  file(GLOB FURROW_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cc)
  add_executable(server_tests ${FURROW_SERVER_TESTS} ${FURROW_TEST_SUPPORT})
  target_include_directories(server_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # GDAL writes the field files the import tests post (support/field_file_writer.h).
  target_link_libraries(server_tests PRIVATE furrow_server furrow_api furrow_storage
    GDAL::GDAL GTest::gtest_main Threads::Threads)
  # The fleet integration tests also run furrow-agent processes.
  target_compile_definitions(server_tests PRIVATE
    FURROWD="$<TARGET_FILE:furrowd>"
    FURROW_AGENT="$<TARGET_FILE:furrow-agent>"
    FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(server_tests furrowd furrow-agent)
  # The HTTPS tests make certificates with openssl and speak to furrowd with curl and Python.
  find_program(FURROW_OPENSSL_PROGRAM openssl REQUIRED)
  find_program(FURROW_CURL_PROGRAM curl REQUIRED)
  find_program(FURROW_PYTHON_PROGRAM python3 REQUIRED)
  target_compile_definitions(server_tests PRIVATE FURROW_OPENSSL="${FURROW_OPENSSL_PROGRAM}"
    FURROW_CURL="${FURROW_CURL_PROGRAM}" FURROW_PYTHON="${FURROW_PYTHON_PROGRAM}")
  # The exports are read back by independent parsers in Node.js (tests/formats, installed by
  # `npm ci --prefix tests/formats` in deploy/run-tests.sh; without them those tests skip).
  target_compile_definitions(server_tests PRIVATE FURROW_NODE="${FURROW_NODE}"
    FURROW_FORMATS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/formats")
  gtest_discover_tests(server_tests DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS server ${FURROW_CONTRACT_PROPERTIES})
  if(FURROW_CONTRACT_PROPERTIES)
    add_test(NAME contract_log_reset COMMAND ${CMAKE_COMMAND} -E rm -rf ${FURROW_CONTRACT_LOG_DIR})
    set_tests_properties(contract_log_reset PROPERTIES FIXTURES_SETUP furrow_contract
      LABELS contract)
    add_test(NAME contract_check COMMAND ${FURROW_NODE}
      ${CMAKE_CURRENT_SOURCE_DIR}/contract/validate_responses.mjs
      --responses ${FURROW_CONTRACT_LOG_DIR} --furrowd $<TARGET_FILE:furrowd>
      --web-dir ${PROJECT_SOURCE_DIR}/server/web)
    set_tests_properties(contract_check PROPERTIES FIXTURES_CLEANUP furrow_contract
      LABELS contract TIMEOUT 300)
    # The checker itself, on small documents and exchanges of its own.
    add_test(NAME contract_checker_test COMMAND ${FURROW_NODE} --test
      ${CMAKE_CURRENT_SOURCE_DIR}/contract/response_contract.test.mjs)
    set_tests_properties(contract_checker_test PROPERTIES LABELS contract)
  endif()
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB FURROW_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc)
  # The field-file bench is a program of its own (below), timing reads and memory per read.
  list(FILTER FURROW_BENCH_SOURCES EXCLUDE REGEX "field_import_bench\\.cc$")
  list(FILTER FURROW_BENCH_SOURCES EXCLUDE REGEX "body_invariant_bench\\.cc$")
  list(FILTER FURROW_BENCH_SOURCES EXCLUDE REGEX "radius_sweep_bench\\.cc$")
  list(FILTER FURROW_BENCH_SOURCES EXCLUDE REGEX "body_area_check\\.cc$")
  if(FURROW_BENCH_SOURCES)
    add_executable(furrow_bench ${FURROW_BENCH_SOURCES})
    target_include_directories(furrow_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(furrow_bench PRIVATE furrow_engine furrow_storage furrow_api
      SQLite::SQLite3 benchmark::benchmark_main)
  endif()
endif()

# Field-file reading: time per read and memory growth per read (tests/bench/field_import_bench.cc).
add_executable(field_import_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/field_import_bench.cc)
target_include_directories(field_import_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(field_import_bench PRIVATE furrow_api GDAL::GDAL)

# The body invariant on the paper field and the property-test fields, planned and simulated
# (tests/bench/body_invariant_bench.cc).
add_executable(body_invariant_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/body_invariant_bench.cc)
target_include_directories(body_invariant_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(body_invariant_bench PRIVATE furrow_engine)

# The turning-radius sweep on the paper and the farm field: planned or refused, time, memory,
# and the drill's seeded-twice share (tests/bench/radius_sweep_bench.cc).
add_executable(radius_sweep_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/radius_sweep_bench.cc)
target_include_directories(radius_sweep_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(radius_sweep_bench PRIVATE furrow_engine)

# The body swept along a mission and its simulated run, measured by GEOS through GDAL's OGR, not
# by the engine (tests/bench/body_area_check.cc; run by tests/bench/drivable_before_after.sh).
add_executable(body_area_check ${CMAKE_CURRENT_SOURCE_DIR}/bench/body_area_check.cc)
target_link_libraries(body_area_check PRIVATE GDAL::GDAL nlohmann_json::nlohmann_json)
add_test(NAME body_area_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench/body_area_check_test.sh
  $<TARGET_FILE:body_area_check>)
set_tests_properties(body_area_check PROPERTIES LABELS bench)

# The DDS layer: real participants on the loopback profile, each test process on its own domain
# (tests/support/dds_domain.h). Tests reach dds/src for the participant internals.
file(GLOB FURROW_DDS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dds/*_test.cc)
if(FURROW_DDS_TESTS AND TARGET furrow_dds)
  add_executable(dds_tests ${FURROW_DDS_TESTS})
  target_include_directories(dds_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${PROJECT_SOURCE_DIR}/dds/src)
  target_link_libraries(dds_tests PRIVATE furrow_dds furrow_fleet_types GTest::gtest_main
    Threads::Threads)
  target_compile_definitions(dds_tests PRIVATE FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(dds_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds)
endif()

# furrow-agent: the control loop and backends in-process, the ros2 backend against the real
# fake-ros2-base process, and the whole furrow-agent process against a test-side FleetLink.
file(GLOB FURROW_AGENT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/agent/*_test.cc)
if(FURROW_AGENT_TESTS AND TARGET furrow_agent_core)
  # A ROS 2 base driver's stand-in, speaking ROS 2's types over Fast DDS.
  add_executable(fake-ros2-base ${CMAKE_CURRENT_SOURCE_DIR}/agent/fake_ros2_base.cc)
  target_link_libraries(fake-ros2-base PRIVATE furrow_agent_core furrow_dds furrow_ros2_msgs
    furrow_fleet_types CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)

  add_executable(agent_tests ${FURROW_AGENT_TESTS}
    ${CMAKE_CURRENT_SOURCE_DIR}/support/child_process.cc)
  target_include_directories(agent_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(agent_tests PRIVATE furrow_agent_core furrow_dds furrow_engine
    nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
  target_compile_definitions(agent_tests PRIVATE
    FURROW_AGENT="$<TARGET_FILE:furrow-agent>"
    FAKE_ROS2_BASE="$<TARGET_FILE:fake-ros2-base>")
  add_dependencies(agent_tests furrow-agent fake-ros2-base)
  gtest_discover_tests(agent_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS agent)
endif()

# The dashboard's formatters (server/web/format.js) in node alone: no browser, no daemon.
if(FURROW_NODE)
  add_test(NAME web_format COMMAND ${FURROW_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/format.test.mjs)
  set_tests_properties(web_format PROPERTIES LABELS browser TIMEOUT 60)
endif()

# The dashboard in headless Debian Chromium (playwright-core from tests/web/package-lock.json,
# installed by `npm ci --prefix tests/web` in deploy/run-tests.sh) against a real furrowd and a
# simulated furrow-agent. Screenshots and the daemons' logs go to web-screenshots/.
set(FURROW_CHROMIUM /usr/bin/chromium)
if(FURROW_NODE AND EXISTS ${FURROW_CHROMIUM}
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules/playwright-core
   AND TARGET furrowd AND TARGET furrow-agent)
  add_test(NAME web_dashboard COMMAND ${FURROW_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard.test.mjs)
  set_tests_properties(web_dashboard PROPERTIES
    LABELS browser
    TIMEOUT 600
    ENVIRONMENT "FURROWD=$<TARGET_FILE:furrowd>;FURROW_AGENT=$<TARGET_FILE:furrow-agent>;CHROMIUM=${FURROW_CHROMIUM};FURROW_WEB_DIR=${PROJECT_SOURCE_DIR}/server/web;FURROW_WEB_SCREENSHOTS=${CMAKE_CURRENT_BINARY_DIR}/web-screenshots")
else()
  message(STATUS "web_dashboard test not registered: it needs node, ${FURROW_CHROMIUM} and "
    "`npm ci --prefix tests/web`")
endif()

# The API contract (tests/contract, its npm packages pinned in package-lock.json and installed
# by `npm ci --prefix tests/contract` in deploy/run-tests.sh): the document `furrowd openapi`
# prints, the one served at /v1/openapi.json, is valid OpenAPI 3.1.
if(FURROW_NODE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/contract/node_modules/@seriousme/openapi-schema-validator
   AND TARGET furrowd)
  add_test(NAME openapi_valid
    COMMAND sh -c "\"$1\" openapi --web-dir \"$2\" > openapi.json && \"$3\" \"$4\" openapi.json"
      openapi_valid $<TARGET_FILE:furrowd> ${PROJECT_SOURCE_DIR}/server/web ${FURROW_NODE}
      ${CMAKE_CURRENT_SOURCE_DIR}/contract/validate_openapi.mjs
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(openapi_valid PROPERTIES LABELS contract)
else()
  message(STATUS "openapi_valid test not registered: it needs node and "
    "`npm ci --prefix tests/contract`")
endif()

# libFuzzer targets, their seed corpora and the bounded CI run (tests/fuzz/run-fuzzers.sh).
if(FURROW_FUZZ)
  add_subdirectory(fuzz)
endif()

# The docs check: README.md's and docs/*.md's relative links and named docs/ files exist, and the
# README's first commands are scripts here, its test command the one CI runs.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME docs_check
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs_check PROPERTIES LABELS docs)
endif()
