# storage: SQLite persistence behind furrow::storage::Store.
file(GLOB FURROW_STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(furrow_storage ${FURROW_STORAGE_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/include/storage/store.h)
set_target_properties(furrow_storage PROPERTIES LINKER_LANGUAGE CXX)
target_include_directories(furrow_storage PUBLIC include PRIVATE src)
target_link_libraries(furrow_storage PUBLIC furrow_engine PRIVATE SQLite::SQLite3 OpenSSL::Crypto
  Threads::Threads)
