# Foxglove bridge (issue 16 item 4, namespace swarmsight::foxglove): the live
# swarm over the Foxglove WebSocket protocol. The protocol logic is pure (JSON,
# frames, channel table, bounded per-client queues; nlohmann-json and the
# embedded message definitions); the component adds Fast DDS raw-CDR readers
# and a Boost.Beast server (Debian libboost-dev, header-only; docs/dependencies.md).
swarmsight_add_library(NAME swarmsight_foxglove SOURCES src/protocol.cpp
  LIBS swarmsight_msg_definitions swarmsight_common nlohmann_json::nlohmann_json)
swarmsight_add_gtest(NAME foxglove_protocol_test SOURCES test/protocol_test.cpp LIBS swarmsight_foxglove)
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
find_package(Boost 1.74 REQUIRED)  # Beast and Asio, header-only
find_package(Threads REQUIRED)
swarmsight_add_component(NAME foxglove_bridge SOURCES foxglove_bridge_component.cpp
  LIBS swarmsight_foxglove Boost::headers Threads::Threads)
