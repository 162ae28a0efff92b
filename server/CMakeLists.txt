# server: the furrowd executable. Boost.Beast lives in http_server.cc alone (one slow TU).
# The dashboard's files: the source tree's by default; a package sets its install location.
set(FURROW_WEB_DIR "${PROJECT_SOURCE_DIR}/server/web" CACHE PATH
  "the directory furrowd serves the dashboard from by default (--web-dir)")
file(GLOB FURROW_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER FURROW_SERVER_SOURCES EXCLUDE REGEX "/main\\.cc$")
if(FURROW_SERVER_SOURCES)
  add_library(furrow_server ${FURROW_SERVER_SOURCES})
  target_include_directories(furrow_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(furrow_server PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW
    FURROW_WEB_DIR="${FURROW_WEB_DIR}")
  target_link_libraries(furrow_server PUBLIC furrow_api furrow_storage Boost::headers
    Threads::Threads CLI11::CLI11)
  # furrowd's own HTTPS (http_server.cc, Asio SSL).
  target_link_libraries(furrow_server PRIVATE OpenSSL::SSL)
  # The fleet link (dds/); FleetManager and furrowd's main need it.
  if(TARGET furrow_dds)
    target_link_libraries(furrow_server PUBLIC furrow_dds)
  endif()
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
  add_executable(furrowd main.cc)
  target_link_libraries(furrowd PRIVATE furrow_server)
endif()
