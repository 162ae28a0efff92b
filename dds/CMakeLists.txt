# dds: the fleet link over Fast DDS (furrowd's FleetLink, the robot's RobotLink). Only the files in
# src/ include Fast DDS headers; the public headers are plain C++.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/FurrowIdl.cmake)
furrow_generate_idl(furrow_fleet_types IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/furrow_fleet.idl)

file(GLOB FURROW_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(furrow_dds ${FURROW_DDS_SOURCES})
target_include_directories(furrow_dds PUBLIC include PRIVATE src)
target_link_libraries(furrow_dds PUBLIC furrow_engine PRIVATE furrow_fleet_types Threads::Threads
  OpenSSL::Crypto)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/agent/CMakeLists.txt)
  add_subdirectory(agent)
endif()
