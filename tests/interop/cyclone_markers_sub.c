/* Cyclone DDS reader of visualization_msgs/MarkerArray on rt/swarm/markers (the viz
 * bridge's output), with rviz2's default QoS (reliable, volatile, keep last 10).
 * usage: cyclone_markers_sub DOMAIN SECONDS
 * For the first array that holds an ellipsoid marker, prints one line per marker
 * and exits 0; exits 3 if none arrived within SECONDS. */
#include "cyclone_common.h"
#include "visualization_msgs/msg/MarkerArray.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s DOMAIN SECONDS\n", argv[0]);
    return 1;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double seconds = atof(argv[2]);
  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "create_participant");
  dds_topic_descriptor_t desc =
      ros2_descriptor(&visualization_msgs_msg_MarkerArray_desc, "visualization_msgs::msg::dds_::MarkerArray_");
  dds_entity_t topic = check_entity(dds_create_topic(p, &desc, "rt/swarm/markers", NULL, NULL), "create_topic");
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  dds_entity_t r = check_entity(dds_create_reader(p, topic, qos, NULL), "create_reader");
  dds_delete_qos(qos);

  void* samples[1] = {NULL};
  dds_sample_info_t info[1];
  const double t0 = wall_now();
  while (wall_now() - t0 < seconds) {
    const int n = dds_take(r, samples, info, 1, 1);
    if (n > 0 && info[0].valid_data) {
      const visualization_msgs_msg_MarkerArray* a = (const visualization_msgs_msg_MarkerArray*)samples[0];
      int has_ellipsoid = 0;
      for (uint32_t i = 0; i < a->markers._length; ++i)
        if (strcmp(a->markers._buffer[i].ns, "swarmsight/ellipsoid") == 0) has_ellipsoid = 1;
      if (has_ellipsoid) {
        for (uint32_t i = 0; i < a->markers._length; ++i) {
          const visualization_msgs_msg_Marker* m = &a->markers._buffer[i];
          printf(
              "marker ns=%s id=%d type=%d action=%d frame=%s pos=%.4f %.4f %.4f scale=%.4f %.4f %.4f "
              "lifetime=%d.%09u points=%u text=%s\n",
              m->ns, m->id, m->type, m->action, m->header.frame_id, m->pose.position.x, m->pose.position.y,
              m->pose.position.z, m->scale.x, m->scale.y, m->scale.z, m->lifetime.sec, m->lifetime.nanosec,
              (unsigned)m->points._length, m->text);
        }
        fflush(stdout);
        dds_return_loan(r, samples, n);
        dds_delete(p);
        return 0;
      }
    }
    if (n > 0) dds_return_loan(r, samples, n);
    sleep_s(0.01);
  }
  fprintf(stderr, "cyclone: no marker array with an ellipsoid in %.1f s\n", seconds);
  dds_delete(p);
  return 3;
}
