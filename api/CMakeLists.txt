# api: JSON codecs, validation and the daemon's request handlers; no sockets.
file(GLOB_RECURSE FURROW_API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(furrow_api ${FURROW_API_SOURCES})
target_include_directories(furrow_api PUBLIC include PRIVATE src)
target_link_libraries(furrow_api PUBLIC furrow_engine furrow_storage nlohmann_json::nlohmann_json
  PRIVATE PROJ::proj OpenSSL::Crypto GDAL::GDAL PkgConfig::LIBZIP)
# The version written into exports (ISOXML's ManagementSoftwareVersion).
target_compile_definitions(furrow_api PRIVATE FURROW_VERSION="${PROJECT_VERSION}")

# The offline `furrow` command: a thin main over the api and engine libraries.
file(GLOB FURROW_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(furrow ${FURROW_CLI_SOURCES})
target_link_libraries(furrow PRIVATE furrow_api)
# Where `furrow experiment paper` finds the paper's field when not run from the checkout.
target_compile_definitions(furrow PRIVATE
  FURROW_PAPER_FIELD="${PROJECT_SOURCE_DIR}/deploy/examples/paper-field.json")
