#pragma once
// Fast DDS for the code that works with DDS directly: the runtime's own
// services, tools, recorders, bridges with a participant of their own, and
// tests. One include for what component.hpp deliberately leaves out (it
// forward-declares these entities): the DDS entities, QoS from presets, the
// per-participant topic cache and every message's PubSubType (msgs.hpp).
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/qos.hpp"
#include "swarmsight/runtime/topic_cache.hpp"
