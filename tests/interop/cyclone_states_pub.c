/* Cyclone DDS writer of swarmsight_msgs/DroneState on rt/swarm/states.
 * usage: cyclone_states_pub DOMAIN DRONE_ID SECONDS [MATCH_TIMEOUT_S [idlc-name|xcdr2|default-rep]]
 * Publishes at 20 Hz with known field values (seq counts up) for SECONDS after
 * the first reader matched, then exits 0; exits 3 if no reader matched within
 * MATCH_TIMEOUT_S (default 10). The last argument breaks one interop rule on
 * purpose, for the negative tests: "idlc-name" keeps idlc's type name
 * (swarmsight_msgs::msg::DroneState), "xcdr2" offers only XCDR2, "default-rep" leaves
 * the data representation to Cyclone's default. */
#include "cyclone_common.h"
#include "swarmsight_msgs/msg/DroneState.h"

int main(int argc, char** argv) {
  if (argc < 4 || argc > 6) {
    fprintf(stderr, "usage: %s DOMAIN DRONE_ID SECONDS [MATCH_TIMEOUT_S [idlc-name|xcdr2|default-rep]]\n", argv[0]);
    return 1;
  }
  const double match_timeout = argc >= 5 ? atof(argv[4]) : 10.0;
  const char* variant = argc >= 6 ? argv[5] : "";
  const int idlc_name = strcmp(variant, "idlc-name") == 0;
  const int xcdr2 = strcmp(variant, "xcdr2") == 0;
  const int default_rep = strcmp(variant, "default-rep") == 0;
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const uint32_t drone_id = (uint32_t)atoi(argv[2]);
  const double seconds = atof(argv[3]);

  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "create_participant");
  dds_topic_descriptor_t desc =
      ros2_descriptor(&swarmsight_msgs_msg_DroneState_desc, idlc_name ? swarmsight_msgs_msg_DroneState_desc.m_typename
                                                                      : "swarmsight_msgs::msg::dds_::DroneState_");
  dds_entity_t topic = check_entity(dds_create_topic(p, &desc, "rt/swarm/states", NULL, NULL), "create_topic");
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 5);
  /* XCDR1: the representation Fast DDS 2.9 reads and writes. */
  dds_data_representation_id_t rep = xcdr2 ? DDS_DATA_REPRESENTATION_XCDR2 : DDS_DATA_REPRESENTATION_XCDR1;
  if (!default_rep) dds_qset_data_representation(qos, 1, &rep);
  dds_entity_t w = check_entity(dds_create_writer(p, topic, qos, NULL), "create_writer");
  dds_delete_qos(qos);

  dds_publication_matched_status_t st;
  const double t0 = wall_now();
  for (;;) {
    dds_get_publication_matched_status(w, &st);
    if (st.current_count > 0) break;
    if (wall_now() - t0 > match_timeout) {
      fprintf(stderr, "cyclone: no reader matched on rt/swarm/states in %.1f s\n", match_timeout);
      dds_delete(p);
      return 3;
    }
    sleep_s(0.01);
  }
  printf("matched %u reader(s)\n", (unsigned)st.current_count);
  fflush(stdout);

  swarmsight_msgs_msg_DroneState s;
  memset(&s, 0, sizeof(s));
  char frame[64];
  snprintf(frame, sizeof(frame), "drone_%u/odom", (unsigned)drone_id);
  s.header.frame_id = frame;
  s.drone_id = drone_id;
  s.pose.position.x = 1.25;
  s.pose.position.y = -3.5;
  s.pose.position.z = 1.5;
  s.pose.orientation.w = 0.70710678118654757;
  s.pose.orientation.z = 0.70710678118654757;
  s.velocity.x = 0.5;
  s.velocity.y = -0.25;
  s.velocity.z = 0.125;
  s.yaw = 1.5707963267948966;
  s.flight_yaw = -0.75;
  s.can_lead = true;
  const double t_start = wall_now();
  uint64_t seq = 0;
  while (wall_now() - t_start < seconds) {
    const double now = wall_now();
    s.header.stamp.sec = (int32_t)now;
    s.header.stamp.nanosec = (uint32_t)((now - (double)(int32_t)now) * 1e9);
    s.seq = ++seq;
    if (dds_write(w, &s) < 0) fprintf(stderr, "cyclone: write failed\n");
    sleep_s(0.05);
  }
  printf("published %llu states\n", (unsigned long long)seq);
  dds_delete(p);
  return 0;
}
