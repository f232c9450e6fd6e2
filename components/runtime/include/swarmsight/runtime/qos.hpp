#pragma once
// A QoS preset (qos_preset.hpp) as Fast DDS reader and writer QoS: the one
// place where swarmsight decides reliability, durability, history and lifespan.
#include <string>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "swarmsight/runtime/qos_preset.hpp"

namespace swarmsight::runtime {

eprosima::fastdds::dds::DataWriterQos writer_qos(QosPreset p, const QosTuning& t = {});
eprosima::fastdds::dds::DataReaderQos reader_qos(QosPreset p, const QosTuning& t = {});

/// "typehash=RIHS01_<hex>;": what rmw_dds_common's encode_type_hash_for_user_data_qos puts in
/// an endpoint's USER_DATA (Iron and later), so `ros2 topic info -v` shows the type hash and
/// rosbag2 stores it. Empty for a null hash (a type without one, as rmw does for version 0).
std::string type_hash_user_data(const char* rihs01);
/// Sets that USER_DATA on a writer's / reader's QoS.
void announce_type_hash(eprosima::fastdds::dds::DataWriterQos& q, const char* rihs01);
void announce_type_hash(eprosima::fastdds::dds::DataReaderQos& q, const char* rihs01);

}  // namespace swarmsight::runtime
