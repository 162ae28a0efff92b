# furrow-agent: the robot side of the fleet link. Links the engine and the DDS layer only (no
# HTTP, no SQLite). Fast DDS headers appear in ros2_backend.cc (and ros2_qos.h) only; main.cc
# talks to the fleet through dds/robot_link.h.
if(NOT COMMAND furrow_generate_idl)
  include(${PROJECT_SOURCE_DIR}/dds/cmake/FurrowIdl.cmake)
endif()
# ROS 2's message layouts with ROS 2's type names (geometry_msgs::msg::dds_::Twist_, ...).
furrow_generate_idl(furrow_ros2_msgs ROS2 IDL_FILES ${PROJECT_SOURCE_DIR}/dds/idl/ros2/ros2_msgs.idl)

# Everything but main(), for the tests: the control loop, the backends.
# The tracking is the engine's MissionTracker (engine/tracker.h), the one Simulate() runs.
add_library(furrow_agent_core STATIC agent.cc progress_file.cc ros2_backend.cc sim_backend.cc)
target_include_directories(furrow_agent_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(furrow_agent_core
  PUBLIC furrow_engine furrow_dds
  PRIVATE furrow_ros2_msgs furrow_fleet_types nlohmann_json::nlohmann_json Threads::Threads)

add_executable(furrow-agent main.cc)
target_link_libraries(furrow-agent PRIVATE furrow_agent_core furrow_dds CLI11::CLI11
                                           nlohmann_json::nlohmann_json Threads::Threads)
