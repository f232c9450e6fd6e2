/* Cyclone DDS playing PX4 behind its Micro XRCE-DDS Agent (issue 20), with px4_msgs
 * types from idl/px4_msgs (PX4 v1.16 layouts) and the agent's QoS (PX4-Autopilot
 * src/modules/uxrce_dds_client/utilities.hpp: writers best effort + transient local,
 * readers best effort + volatile).
 * usage: cyclone_px4_agent DOMAIN SECONDS OFFBOARD_AFTER_S
 *
 * Publishes, for SECONDS:
 *  - rt/fmu/out/vehicle_odometry at 64 Hz: sample k at PX4 time 50 s + k/64 s, a known
 *    trajectory in NED with s = k/64:  p_N = (k/256, 1.5 sin s, -(1 + s/10)) [m] (x exact in
 *    float, so a reader can tell k from it), yaw psi_N = wrap(0.3 s - 1), level; FRD body;
 *    velocity the derivative, in NED; reset_counter 0 until s = 6 s, then 1 (an estimator
 *    reset without a jump: only the counter tells);
 *  - rt/fmu/out/vehicle_status_v1 at 5 Hz: nav_state POSCTL (2) until OFFBOARD_AFTER_S,
 *    then OFFBOARD (14).
 * Reads rt/fmu/in/trajectory_setpoint and prints every sample with the nav_state this
 * "PX4" had published when it arrived:
 *    setpoint t=<s> offboard=<0|1> pos=<x> <y> <z> yaw=<rad> yawspeed=<rad/s>
 * and at the end "setpoints_before_offboard N" and "setpoints_in_offboard M". Exit 0. */
#include <math.h>

#include "cyclone_common.h"
#include "px4_msgs/msg/TrajectorySetpoint.h"
#include "px4_msgs/msg/VehicleOdometry.h"
#include "px4_msgs/msg/VehicleStatus.h"

static dds_qos_t* px4_writer_qos(void) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_data_representation_id_t rep = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &rep);
  return q;
}

static double wrap(double a) {
  a = fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN SECONDS OFFBOARD_AFTER_S\n", argv[0]);
    return 1;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double seconds = atof(argv[2]);
  const double offboard_after = atof(argv[3]);

  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "create_participant");
  dds_topic_descriptor_t odom_desc =
      ros2_descriptor(&px4_msgs_msg_VehicleOdometry_desc, "px4_msgs::msg::dds_::VehicleOdometry_");
  dds_topic_descriptor_t status_desc =
      ros2_descriptor(&px4_msgs_msg_VehicleStatus_desc, "px4_msgs::msg::dds_::VehicleStatus_");
  dds_topic_descriptor_t sp_desc =
      ros2_descriptor(&px4_msgs_msg_TrajectorySetpoint_desc, "px4_msgs::msg::dds_::TrajectorySetpoint_");
  dds_entity_t odom_topic =
      check_entity(dds_create_topic(p, &odom_desc, "rt/fmu/out/vehicle_odometry", NULL, NULL), "topic odometry");
  dds_entity_t status_topic =
      check_entity(dds_create_topic(p, &status_desc, "rt/fmu/out/vehicle_status_v1", NULL, NULL), "topic status");
  dds_entity_t sp_topic =
      check_entity(dds_create_topic(p, &sp_desc, "rt/fmu/in/trajectory_setpoint", NULL, NULL), "topic setpoint");
  dds_qos_t* wq = px4_writer_qos();
  dds_entity_t odom_w = check_entity(dds_create_writer(p, odom_topic, wq, NULL), "writer odometry");
  dds_entity_t status_w = check_entity(dds_create_writer(p, status_topic, wq, NULL), "writer status");
  dds_delete_qos(wq);
  dds_qos_t* rq = dds_create_qos();
  dds_qset_reliability(rq, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(rq, DDS_DURABILITY_VOLATILE);
  dds_qset_history(rq, DDS_HISTORY_KEEP_LAST, 20);
  dds_data_representation_id_t rep = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(rq, 1, &rep);
  dds_entity_t sp_r = check_entity(dds_create_reader(p, sp_topic, rq, NULL), "reader setpoint");
  dds_delete_qos(rq);
  printf("px4 agent up on domain %d\n", (int)domain);
  fflush(stdout);

  const double t0 = wall_now();
  /* PX4 time 50 s + s is sample k's, published at wall t0 + s (or a little later):
   * our clock minus PX4's is t0 - 50 s plus the delay. */
  printf("t0=%.6f\n", t0);
  fflush(stdout);
  long k = 0;
  double next_status = 0.0;
  int offboard = 0;
  unsigned before = 0, during = 0;
  void* samples[20] = {NULL};
  dds_sample_info_t info[20];
  for (;;) {
    const double t = wall_now() - t0;
    if (t >= seconds) break;
    if (!offboard && t >= offboard_after) {
      offboard = 1;
      next_status = t; /* say so at once */
    }
    if (t >= next_status) {
      px4_msgs_msg_VehicleStatus st;
      memset(&st, 0, sizeof st);
      st.timestamp = (uint64_t)((50.0 + t) * 1e6);
      st.arming_state = 2;
      st.nav_state = offboard ? 14 : 2;
      st.nav_state_user_intention = st.nav_state;
      dds_write(status_w, &st);
      next_status += 0.2;
    }
    while ((double)k / 64.0 <= t) {
      const double s = (double)k / 64.0;
      px4_msgs_msg_VehicleOdometry o;
      memset(&o, 0, sizeof o);
      o.timestamp = (uint64_t)llround((50.0 + s) * 1e6);
      o.timestamp_sample = o.timestamp;
      o.pose_frame = 1;
      o.position[0] = (float)((double)k / 256.0);
      o.position[1] = (float)(1.5 * sin(s));
      o.position[2] = (float)(-(1.0 + s / 10.0));
      const double psi = wrap(0.3 * s - 1.0);
      o.q[0] = (float)cos(psi / 2);
      o.q[1] = 0.0f;
      o.q[2] = 0.0f;
      o.q[3] = (float)sin(psi / 2);
      o.velocity_frame = 1;
      o.velocity[0] = 0.25f;
      o.velocity[1] = (float)(1.5 * cos(s));
      o.velocity[2] = -0.1f;
      o.angular_velocity[2] = 0.3f;
      for (int i = 0; i < 3; ++i) {
        o.position_variance[i] = 0.01f * (float)(i + 1);
        o.orientation_variance[i] = 0.001f;
        o.velocity_variance[i] = 0.05f;
      }
      o.reset_counter = s >= 6.0 ? 1 : 0;
      dds_write(odom_w, &o);
      ++k;
    }
    int n;
    while ((n = dds_take(sp_r, samples, info, 20, 20)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const px4_msgs_msg_TrajectorySetpoint* sp = (const px4_msgs_msg_TrajectorySetpoint*)samples[i];
        if (offboard)
          ++during;
        else
          ++before;
        printf("setpoint t=%.4f offboard=%d pos=%.6f %.6f %.6f yaw=%.7f yawspeed=%.7f\n", t, offboard, sp->position[0],
               sp->position[1], sp->position[2], sp->yaw, sp->yawspeed);
      }
      dds_return_loan(sp_r, samples, n);
    }
    sleep_s(0.002); /* pacing of the 64 Hz publisher loop, not synchronisation */
  }
  printf("published %ld odometry\n", k);
  printf("setpoints_before_offboard %u\n", before);
  printf("setpoints_in_offboard %u\n", during);
  fflush(stdout);
  dds_delete(p);
  return 0;
}
