/* Shared by the Cyclone DDS interop programs: ROS 2 type names and a
 * loopback-only participant.
 *
 * idlc names a type after its IDL scope ("swarmsight_msgs::msg::DroneState");
 * ROS 2 (and our fastddsgen -typeros2 types) call it
 * "swarmsight_msgs::msg::dds_::DroneState_". DDS matches endpoints by topic
 * AND type name, so each program copies the generated descriptor and sets the
 * ROS 2 name (the types are generated with idlc -t: no XTypes type
 * information, the type name alone decides, as with Fast DDS 2.9).
 *
 * Loopback only: CYCLONEDDS_URI (set by the test) points to cyclone_loopback.xml.
 */
#ifndef SWARMSIGHT_CYCLONE_COMMON_H
#define SWARMSIGHT_CYCLONE_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"

static inline dds_topic_descriptor_t ros2_descriptor(const dds_topic_descriptor_t* gen, const char* ros2_type_name) {
  dds_topic_descriptor_t d = *gen;
  d.m_typename = ros2_type_name;
  return d;
}

static inline double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline void sleep_s(double s) {
  struct timespec ts;
  ts.tv_sec = (time_t)s;
  ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
  nanosleep(&ts, NULL); /* pacing of a publisher loop, not synchronisation */
}

static inline dds_entity_t check_entity(dds_entity_t e, const char* what) {
  if (e < 0) {
    fprintf(stderr, "cyclone: %s failed: %s\n", what, dds_strretcode(-e));
    exit(2);
  }
  return e;
}

#endif
