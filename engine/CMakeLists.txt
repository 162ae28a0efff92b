# engine: pure computation (geometry, planning, control, simulation, metrics). No I/O, no JSON.
file(GLOB_RECURSE FURROW_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(furrow_engine ${FURROW_ENGINE_SOURCES})
target_include_directories(furrow_engine PUBLIC include PRIVATE src)
target_link_libraries(furrow_engine PUBLIC Eigen3::Eigen Boost::headers)
