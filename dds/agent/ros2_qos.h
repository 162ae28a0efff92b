// ROS 2's default QoS for topics ("rmw_qos_profile_default"): reliable, volatile, keep-last
// 10. Shared by the ros2 backend and the fake base of the tests. Includes Fast DDS: only for
// translation units that talk DDS.
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace furrow::agent {

template <typename Qos>
Qos Ros2DefaultQos() {
  namespace fdds = eprosima::fastdds::dds;
  Qos qos;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 10;
  return qos;
}

inline eprosima::fastdds::dds::DataWriterQos Ros2WriterQos() {
  return Ros2DefaultQos<eprosima::fastdds::dds::DataWriterQos>();
}
inline eprosima::fastdds::dds::DataReaderQos Ros2ReaderQos() {
  return Ros2DefaultQos<eprosima::fastdds::dds::DataReaderQos>();
}

}  // namespace furrow::agent
