/* Cyclone DDS reader of the frame tree, written from ROS 2's layouts and tf's
 * conventions (not from swarmsight's code): tf2_msgs/TFMessage on rt/tf (tf2_ros
 * DynamicListenerQoS: reliable, volatile, keep last 100) and rt/tf_static
 * (StaticListenerQoS: reliable, transient local, keep last 100), and the corrected
 * nav_msgs/Odometry on rt/drone_<id>/odometry (reliable, keep last 10, as rviz2).
 *
 * usage: cyclone_tf_sub DOMAIN SECONDS MIN_CHECKED MIN_OFFSETS ID [ID ...]
 *
 * For every drone it looks up, at the stamp of each corrected odometry sample,
 *   swarm/odom -> drone_<id>/odom        (/tf, interpolated as tf2 does: lerp + slerp)
 *   drone_<id>/odom -> drone_<id>/base_link (/tf, exact stamp)
 *   drone_<id>/base_link -> camera_link -> camera_optical_frame (/tf_static)
 * composes swarm/odom -> base_link (a transform parent->child is the pose of the
 * child in the parent: p_parent = R p_child + t) and compares it with the odometry
 * pose. Exits 0 once every drone has MIN_CHECKED checked samples, MIN_OFFSETS
 * distinct swarm/odom -> odom translations and both static transforms; prints
 * per drone: checked count, max position/rotation error, the last sample's pose
 * and the camera_optical_frame pose in swarm/odom. Exits 3 at the deadline. */
#include <math.h>

#include "cyclone_common.h"
#include "nav_msgs/msg/Odometry.h"
#include "tf2_msgs/msg/TFMessage.h"

#define MAX_DRONES 8
#define MAX_SAMPLES 8192

typedef struct {
  double x, y, z, w;
} quat;
typedef struct {
  long long stamp; /* ns */
  double t[3];
  quat q;
} xform;
typedef struct {
  unsigned id;
  dds_entity_t odom_reader;
  xform drift[MAX_SAMPLES]; /* swarm/odom -> odom */
  int n_drift;
  xform vio[MAX_SAMPLES]; /* odom -> base_link */
  int n_vio;
  xform odom[MAX_SAMPLES]; /* corrected odometry, swarm/odom -> base_link */
  int n_odom;
  int have_cam, have_opt;
  xform cam, opt; /* base_link -> camera_link, camera_link -> camera_optical_frame */
  int checked;
  double max_pos_err, max_rot_err;
  int last_checked; /* index into odom */
} drone;

static drone drones[MAX_DRONES];
static int n_drones;

static quat qmul(quat a, quat b) {
  quat r = {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
  return r;
}
static void qrot(quat q, const double v[3], double out[3]) {
  quat p = {v[0], v[1], v[2], 0.0}, c = {-q.x, -q.y, -q.z, q.w};
  quat r = qmul(qmul(q, p), c);
  out[0] = r.x;
  out[1] = r.y;
  out[2] = r.z;
}
static quat qnorm(quat q) {
  const double n = sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  quat r = {q.x / n, q.y / n, q.z / n, q.w / n};
  return r;
}
/* Angle between two rotations [rad]. */
static double qangle(quat a, quat b) {
  double d = fabs(a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w);
  if (d > 1.0) d = 1.0;
  return 2.0 * acos(d);
}
static quat qslerp(quat a, quat b, double s) {
  double d = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  if (d < 0) {
    b.x = -b.x, b.y = -b.y, b.z = -b.z, b.w = -b.w;
    d = -d;
  }
  if (d > 0.9995) {
    quat r = {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), a.z + s * (b.z - a.z), a.w + s * (b.w - a.w)};
    return qnorm(r);
  }
  const double th = acos(d), sa = sin((1 - s) * th) / sin(th), sb = sin(s * th) / sin(th);
  quat r = {sa * a.x + sb * b.x, sa * a.y + sb * b.y, sa * a.z + sb * b.z, sa * a.w + sb * b.w};
  return r;
}
/* X_AC = X_AB X_BC */
static xform compose(xform ab, xform bc) {
  xform r;
  double v[3];
  qrot(ab.q, bc.t, v);
  for (int i = 0; i < 3; ++i) r.t[i] = v[i] + ab.t[i];
  r.q = qnorm(qmul(ab.q, bc.q));
  r.stamp = bc.stamp;
  return r;
}

static drone* find_drone(const char* frame, const char* suffix) {
  unsigned id;
  char rest[64];
  if (sscanf(frame, "drone_%u/%63s", &id, rest) != 2 || strcmp(rest, suffix) != 0) return NULL;
  for (int i = 0; i < n_drones; ++i)
    if (drones[i].id == id) return &drones[i];
  return NULL;
}

static xform from_msg(const geometry_msgs_msg_TransformStamped* m) {
  xform x;
  x.stamp = (long long)m->header.stamp.sec * 1000000000LL + m->header.stamp.nanosec;
  x.t[0] = m->transform.translation.x;
  x.t[1] = m->transform.translation.y;
  x.t[2] = m->transform.translation.z;
  x.q.x = m->transform.rotation.x;
  x.q.y = m->transform.rotation.y;
  x.q.z = m->transform.rotation.z;
  x.q.w = m->transform.rotation.w;
  return x;
}

static void on_transform(const geometry_msgs_msg_TransformStamped* m) {
  drone* d;
  const xform x = from_msg(m);
  if (strcmp(m->header.frame_id, "swarm/odom") == 0 && (d = find_drone(m->child_frame_id, "odom"))) {
    if (d->n_drift < MAX_SAMPLES) d->drift[d->n_drift++] = x;
  } else if ((d = find_drone(m->header.frame_id, "odom")) && find_drone(m->child_frame_id, "base_link") == d) {
    if (d->n_vio < MAX_SAMPLES) d->vio[d->n_vio++] = x;
  } else if ((d = find_drone(m->header.frame_id, "base_link")) && find_drone(m->child_frame_id, "camera_link") == d) {
    d->cam = x, d->have_cam = 1;
  } else if ((d = find_drone(m->header.frame_id, "camera_link")) &&
             find_drone(m->child_frame_id, "camera_optical_frame") == d) {
    d->opt = x, d->have_opt = 1;
  }
}

static void take_tf(dds_entity_t r) {
  void* samples[16] = {NULL};
  dds_sample_info_t info[16];
  int n;
  while ((n = dds_take(r, samples, info, 16, 16)) > 0) {
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const tf2_msgs_msg_TFMessage* m = (const tf2_msgs_msg_TFMessage*)samples[i];
      for (uint32_t k = 0; k < m->transforms._length; ++k) on_transform(&m->transforms._buffer[k]);
    }
    dds_return_loan(r, samples, n);
  }
}

static void take_odom(drone* d) {
  void* samples[16] = {NULL};
  dds_sample_info_t info[16];
  int n;
  while ((n = dds_take(d->odom_reader, samples, info, 16, 16)) > 0) {
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data || d->n_odom >= MAX_SAMPLES) continue;
      const nav_msgs_msg_Odometry* o = (const nav_msgs_msg_Odometry*)samples[i];
      char child[64];
      snprintf(child, sizeof(child), "drone_%u/base_link", d->id);
      if (strcmp(o->header.frame_id, "swarm/odom") != 0 || strcmp(o->child_frame_id, child) != 0) {
        fprintf(stderr, "cyclone: odometry of drone %u in %s -> %s, expected swarm/odom -> %s\n", d->id,
                o->header.frame_id, o->child_frame_id, child);
        exit(4);
      }
      xform x;
      x.stamp = (long long)o->header.stamp.sec * 1000000000LL + o->header.stamp.nanosec;
      x.t[0] = o->pose.pose.position.x;
      x.t[1] = o->pose.pose.position.y;
      x.t[2] = o->pose.pose.position.z;
      x.q.x = o->pose.pose.orientation.x;
      x.q.y = o->pose.pose.orientation.y;
      x.q.z = o->pose.pose.orientation.z;
      x.q.w = o->pose.pose.orientation.w;
      d->odom[d->n_odom++] = x;
    }
    dds_return_loan(d->odom_reader, samples, n);
  }
}

/* tf2's lookup of swarm/odom -> odom at `stamp`: exact, or interpolated between
 * the neighbours; 0 if the stamp is outside what was received (tf2 would refuse to extrapolate). */
static int lookup_drift(const drone* d, long long stamp, xform* out) {
  const xform* lo = NULL;
  const xform* hi = NULL;
  for (int i = 0; i < d->n_drift; ++i) {
    const xform* x = &d->drift[i];
    if (x->stamp <= stamp && (!lo || x->stamp > lo->stamp)) lo = x;
    if (x->stamp >= stamp && (!hi || x->stamp < hi->stamp)) hi = x;
  }
  if (!lo || !hi) return 0;
  if (lo->stamp == hi->stamp) {
    *out = *lo;
    return 1;
  }
  const double s = (double)(stamp - lo->stamp) / (double)(hi->stamp - lo->stamp);
  for (int k = 0; k < 3; ++k) out->t[k] = lo->t[k] + s * (hi->t[k] - lo->t[k]);
  out->q = qslerp(lo->q, hi->q, s);
  out->stamp = stamp;
  return 1;
}

static void evaluate(drone* d) {
  d->checked = 0;
  d->max_pos_err = d->max_rot_err = 0.0;
  for (int i = 0; i < d->n_odom; ++i) {
    const xform* o = &d->odom[i];
    const xform* v = NULL;
    for (int k = d->n_vio - 1; k >= 0; --k)
      if (d->vio[k].stamp == o->stamp) {
        v = &d->vio[k];
        break;
      }
    xform sw;
    if (!v || !lookup_drift(d, o->stamp, &sw)) continue;
    const xform sb = compose(sw, *v);
    double e = 0.0;
    for (int k = 0; k < 3; ++k) e += (sb.t[k] - o->t[k]) * (sb.t[k] - o->t[k]);
    e = sqrt(e);
    const double r = qangle(sb.q, qnorm(o->q));
    if (e > d->max_pos_err) d->max_pos_err = e;
    if (r > d->max_rot_err) d->max_rot_err = r;
    d->checked++;
    d->last_checked = i;
  }
}

static int distinct_offsets(const drone* d) {
  int n = 0;
  for (int i = 0; i < d->n_drift; ++i) {
    int seen = 0;
    for (int j = 0; j < i && !seen; ++j)
      seen = fabs(d->drift[i].t[0] - d->drift[j].t[0]) < 1e-12 && fabs(d->drift[i].t[1] - d->drift[j].t[1]) < 1e-12 &&
             fabs(d->drift[i].t[2] - d->drift[j].t[2]) < 1e-12;
    n += !seen;
  }
  return n;
}

static dds_entity_t tf_reader(dds_entity_t p, const dds_topic_descriptor_t* desc, const char* name, int transient) {
  dds_entity_t topic = check_entity(dds_create_topic(p, desc, name, NULL, NULL), "create_topic");
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, transient ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 100);
  dds_data_representation_id_t rep = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &rep);
  dds_entity_t r = check_entity(dds_create_reader(p, topic, qos, NULL), "create_reader");
  dds_delete_qos(qos);
  return r;
}

int main(int argc, char** argv) {
  if (argc < 6) {
    fprintf(stderr, "usage: %s DOMAIN SECONDS MIN_CHECKED MIN_OFFSETS ID [ID ...]\n", argv[0]);
    return 1;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double seconds = atof(argv[2]);
  const int min_checked = atoi(argv[3]), min_offsets = atoi(argv[4]);
  for (int i = 5; i < argc && n_drones < MAX_DRONES; ++i) drones[n_drones++].id = (unsigned)atoi(argv[i]);

  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "create_participant");
  dds_topic_descriptor_t tf_desc = ros2_descriptor(&tf2_msgs_msg_TFMessage_desc, "tf2_msgs::msg::dds_::TFMessage_");
  const dds_entity_t tf = tf_reader(p, &tf_desc, "rt/tf", 0);
  const dds_entity_t tf_static = tf_reader(p, &tf_desc, "rt/tf_static", 1);
  dds_topic_descriptor_t odom_desc = ros2_descriptor(&nav_msgs_msg_Odometry_desc, "nav_msgs::msg::dds_::Odometry_");
  for (int i = 0; i < n_drones; ++i) {
    char name[64];
    snprintf(name, sizeof(name), "rt/drone_%u/odometry", drones[i].id);
    dds_entity_t topic = check_entity(dds_create_topic(p, &odom_desc, name, NULL, NULL), "create_topic");
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
    drones[i].odom_reader = check_entity(dds_create_reader(p, topic, qos, NULL), "create_reader");
    dds_delete_qos(qos);
  }
  printf("readers on rt/tf, rt/tf_static and %d odometry topics\n", n_drones);
  fflush(stdout);

  const double t0 = wall_now();
  int done = 0;
  double last_eval = 0.0;
  while (!done && wall_now() - t0 < seconds) {
    take_tf(tf);
    take_tf(tf_static);
    for (int i = 0; i < n_drones; ++i) take_odom(&drones[i]);
    if (wall_now() - last_eval > 0.25) { /* re-check everything received so far */
      last_eval = wall_now();
      done = 1;
      for (int i = 0; i < n_drones; ++i) {
        evaluate(&drones[i]);
        done = done && drones[i].have_cam && drones[i].have_opt && drones[i].checked >= min_checked &&
               distinct_offsets(&drones[i]) >= min_offsets;
      }
    }
    sleep_s(0.005); /* polling pace, not synchronisation */
  }
  for (int i = 0; i < n_drones; ++i) {
    drone* d = &drones[i];
    evaluate(d);
    printf("drone %u: checked=%d offsets=%d static=%d%d tf_vio=%d tf_drift=%d odom=%d max_pos_err=%.3e max_rot_err=%.3e\n",
           d->id, d->checked, distinct_offsets(d), d->have_cam, d->have_opt, d->n_vio, d->n_drift, d->n_odom,
           d->max_pos_err, d->max_rot_err);
    if (d->checked > 0 && d->have_cam && d->have_opt) {
      /* The optical frame in swarm/odom through the whole chain, at the last checked stamp. */
      const xform* o = &d->odom[d->last_checked];
      const xform* v = NULL;
      for (int k = d->n_vio - 1; k >= 0; --k)
        if (d->vio[k].stamp == o->stamp) v = &d->vio[k];
      xform sw;
      lookup_drift(d, o->stamp, &sw);
      const xform so = compose(compose(compose(sw, *v), d->cam), d->opt);
      const double z[3] = {0, 0, 1};
      double zs[3];
      qrot(so.q, z, zs);
      printf("drone %u: odom=%.9f %.9f %.9f %.9f %.9f %.9f %.9f optical=%.9f %.9f %.9f zaxis=%.9f %.9f %.9f\n", d->id,
             o->t[0], o->t[1], o->t[2], o->q.x, o->q.y, o->q.z, o->q.w, so.t[0], so.t[1], so.t[2], zs[0], zs[1], zs[2]);
    }
  }
  fflush(stdout);
  dds_delete(p);
  if (!done) {
    fprintf(stderr, "cyclone: frame tree incomplete after %.1f s\n", seconds);
    return 3;
  }
  return 0;
}
