#pragma once
// The one header a component author includes (docs/sdk.md): the Component
// base class with typed publishers and subscriptions, timers, parameters,
// clock, logger and drop counters; the registration macro; topic names and
// QoS presets; every message type (swarmsight/msg_types.hpp). No Fast DDS
// header (the ctest component_header_has_no_fastdds checks it).
//
//   #include <swarmsight/component.hpp>
//   class Mine : public swarmsight::runtime::Component { ... };
//   SWARMSIGHT_REGISTER_COMPONENT(Mine, "mine")
//
// Built against an installed swarmsight with find_package(swarmsight) and
// swarmsight_add_component() (examples/out_of_tree_component).
#include "swarmsight/common/params.hpp"
#include "swarmsight/runtime/component.hpp"
#include "swarmsight/runtime/qos_preset.hpp"
#include "swarmsight/runtime/registry.hpp"
#include "swarmsight/runtime/topics.hpp"
