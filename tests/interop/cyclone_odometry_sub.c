/* Cyclone DDS reader of nav_msgs/Odometry on rt/drone_<id>/odometry (the corrected
 * odometry a swarmsight container publishes).
 * usage: cyclone_odometry_sub DOMAIN DRONE_ID SECONDS
 * Prints every field the test checks for the first valid sample and exits 0;
 * exits 3 if nothing arrived within SECONDS. */
#include "cyclone_common.h"
#include "nav_msgs/msg/Odometry.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN DRONE_ID SECONDS\n", argv[0]);
    return 1;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const unsigned drone_id = (unsigned)atoi(argv[2]);
  const double seconds = atof(argv[3]);
  char topic_name[128];
  snprintf(topic_name, sizeof(topic_name), "rt/drone_%u/odometry", drone_id);

  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "create_participant");
  dds_topic_descriptor_t desc = ros2_descriptor(&nav_msgs_msg_Odometry_desc, "nav_msgs::msg::dds_::Odometry_");
  dds_entity_t topic = check_entity(dds_create_topic(p, &desc, topic_name, NULL, NULL), "create_topic");
  dds_qos_t* qos = dds_create_qos();
  /* rviz2's default: reliable, volatile, keep last 10. */
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  dds_data_representation_id_t rep = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &rep);
  dds_entity_t r = check_entity(dds_create_reader(p, topic, qos, NULL), "create_reader");
  dds_delete_qos(qos);
  printf("reader on %s\n", topic_name);
  fflush(stdout);

  void* samples[1] = {NULL};
  dds_sample_info_t info[1];
  const double t0 = wall_now();
  while (wall_now() - t0 < seconds) {
    const int n = dds_take(r, samples, info, 1, 1);
    if (n > 0 && info[0].valid_data) {
      const nav_msgs_msg_Odometry* o = (const nav_msgs_msg_Odometry*)samples[0];
      printf("frame_id=%s child_frame_id=%s\n", o->header.frame_id, o->child_frame_id);
      printf("stamp=%d.%09u\n", o->header.stamp.sec, o->header.stamp.nanosec);
      printf("position=%.6f %.6f %.6f\n", o->pose.pose.position.x, o->pose.pose.position.y, o->pose.pose.position.z);
      printf("orientation=%.6f %.6f %.6f %.6f\n", o->pose.pose.orientation.x, o->pose.pose.orientation.y,
             o->pose.pose.orientation.z, o->pose.pose.orientation.w);
      printf("pose_cov_diag=%.6f %.6f %.6f %.6f %.6f %.6f\n", o->pose.covariance[0], o->pose.covariance[7],
             o->pose.covariance[14], o->pose.covariance[21], o->pose.covariance[28], o->pose.covariance[35]);
      printf("twist_linear=%.6f %.6f %.6f\n", o->twist.twist.linear.x, o->twist.twist.linear.y,
             o->twist.twist.linear.z);
      fflush(stdout);
      dds_return_loan(r, samples, n);
      dds_delete(p);
      return 0;
    }
    if (n > 0) dds_return_loan(r, samples, n);
    sleep_s(0.01);
  }
  fprintf(stderr, "cyclone: no odometry on %s in %.1f s\n", topic_name, seconds);
  dds_delete(p);
  return 3;
}
