import os
root='/work/main/idl'
def w(pkg, name, body, includes=(), doc=None, consts=None):
    d=os.path.join(root,pkg,'msg'); os.makedirs(d,exist_ok=True)
    s=''
    if doc: s+=''.join('// '+l+'\n' for l in doc.strip().split('\n'))
    g=f'SWARMSIGHT_IDL_{pkg.upper()}_MSG_{name.upper()}'
    s+=f'#ifndef {g}\n#define {g}\n\n'
    for inc in includes: s+=f'#include "{inc}.idl"\n'
    if includes: s+='\n'
    s+=f'module {pkg} {{\n  module msg {{\n'
    if consts:
        s+=f'    module {name}_Constants {{\n'
        for c in consts: s+=f'      const {c};\n'
        s+='    };\n'
    s+=f'    struct {name} {{\n'
    for line in body.strip().split('\n'):
        line=line.strip()
        if line: s+=f'      {line}\n'
    s+='    };\n  };\n};\n\n#endif\n'
    open(os.path.join(d,name+'.idl'),'w').write(s)

ros='Identical, field for field, to the ROS 2 Humble/Jazzy definition (rosidl IDL) so ROS 2 tools decode it.'
T='builtin_interfaces/msg/Time'; H='std_msgs/msg/Header'
w('builtin_interfaces','Time','int32 sec;\nuint32 nanosec;',doc=ros)
w('builtin_interfaces','Duration','int32 sec;\nuint32 nanosec;',doc=ros)
w('std_msgs','Header','builtin_interfaces::msg::Time stamp;\nstring frame_id;',[T],doc=ros)
w('std_msgs','ColorRGBA','float r;\nfloat g;\nfloat b;\nfloat a;',doc=ros)
w('geometry_msgs','Point','double x;\ndouble y;\ndouble z;',doc=ros)
w('geometry_msgs','Vector3','double x;\ndouble y;\ndouble z;',doc=ros)
w('geometry_msgs','Quaternion','double x;\ndouble y;\ndouble z;\ndouble w;',doc=ros+'\nROS 2 defaults w to 1; C++ code here sets it explicitly.')
w('geometry_msgs','Pose','geometry_msgs::msg::Point position;\ngeometry_msgs::msg::Quaternion orientation;',['geometry_msgs/msg/Point','geometry_msgs/msg/Quaternion'],doc=ros)
w('geometry_msgs','PoseWithCovariance','geometry_msgs::msg::Pose pose;\ndouble covariance[36];',['geometry_msgs/msg/Pose'],doc=ros+'\ncovariance: row-major 6x6 over (x, y, z, rot x, rot y, rot z).')
w('geometry_msgs','PoseStamped','std_msgs::msg::Header header;\ngeometry_msgs::msg::Pose pose;',[H,'geometry_msgs/msg/Pose'],doc=ros)
w('geometry_msgs','Twist','geometry_msgs::msg::Vector3 linear;\ngeometry_msgs::msg::Vector3 angular;',['geometry_msgs/msg/Vector3'],doc=ros)
w('geometry_msgs','TwistWithCovariance','geometry_msgs::msg::Twist twist;\ndouble covariance[36];',['geometry_msgs/msg/Twist'],doc=ros)
w('nav_msgs','Odometry','std_msgs::msg::Header header;\nstring child_frame_id;\ngeometry_msgs::msg::PoseWithCovariance pose;\ngeometry_msgs::msg::TwistWithCovariance twist;',[H,'geometry_msgs/msg/PoseWithCovariance','geometry_msgs/msg/TwistWithCovariance'],doc=ros+'\nswarmsight: header.frame_id = "drone_<id>/odom" (the drone\'s VIO world W), child_frame_id = "drone_<id>/base_link" (B, FLU).')
w('sensor_msgs','RegionOfInterest','uint32 x_offset;\nuint32 y_offset;\nuint32 height;\nuint32 width;\nboolean do_rectify;',doc=ros)
w('sensor_msgs','Image','std_msgs::msg::Header header;\nuint32 height;\nuint32 width;\nstring encoding;\nuint8 is_bigendian;\nuint32 step;\nsequence<uint8> data;',[H],doc=ros+'\nswarmsight depth: encoding "32FC1" (m) or "16UC1" (mm), 0 = invalid; gray: "mono8".')
w('sensor_msgs','CameraInfo','std_msgs::msg::Header header;\nuint32 height;\nuint32 width;\nstring distortion_model;\nsequence<double> d;\ndouble k[9];\ndouble r[9];\ndouble p[12];\nuint32 binning_x;\nuint32 binning_y;\nsensor_msgs::msg::RegionOfInterest roi;',[H,'sensor_msgs/msg/RegionOfInterest'],doc=ros)
w('sensor_msgs','CompressedImage','std_msgs::msg::Header header;\nstring format;\nsequence<uint8> data;',[H],doc=ros)
w('visualization_msgs','UVCoordinate','float u;\nfloat v;',doc=ros)
w('visualization_msgs','MeshFile','string filename;\nsequence<uint8> data;',doc=ros)
w('visualization_msgs','Marker','''std_msgs::msg::Header header;
string ns;
int32 id;
int32 type;
int32 action;
geometry_msgs::msg::Pose pose;
geometry_msgs::msg::Vector3 scale;
std_msgs::msg::ColorRGBA color;
builtin_interfaces::msg::Duration lifetime;
boolean frame_locked;
sequence<geometry_msgs::msg::Point> points;
sequence<std_msgs::msg::ColorRGBA> colors;
string texture_resource;
sensor_msgs::msg::CompressedImage texture;
sequence<visualization_msgs::msg::UVCoordinate> uv_coordinates;
string text;
string mesh_resource;
visualization_msgs::msg::MeshFile mesh_file;
boolean mesh_use_embedded_materials;''',[H,'geometry_msgs/msg/Pose','geometry_msgs/msg/Vector3','geometry_msgs/msg/Point','std_msgs/msg/ColorRGBA','builtin_interfaces/msg/Duration','sensor_msgs/msg/CompressedImage','visualization_msgs/msg/UVCoordinate','visualization_msgs/msg/MeshFile'],doc=ros,
 consts=['int32 ARROW = 0','int32 CUBE = 1','int32 SPHERE = 2','int32 CYLINDER = 3','int32 LINE_STRIP = 4','int32 LINE_LIST = 5','int32 CUBE_LIST = 6','int32 SPHERE_LIST = 7','int32 POINTS = 8','int32 TEXT_VIEW_FACING = 9','int32 MESH_RESOURCE = 10','int32 TRIANGLE_LIST = 11','int32 ARROW_STRIP = 12','int32 ADD = 0','int32 MODIFY = 0','int32 DELETE = 2','int32 DELETEALL = 3'])
w('visualization_msgs','MarkerArray','sequence<visualization_msgs::msg::Marker> markers;',['visualization_msgs/msg/Marker'],doc=ros)
w('rosgraph_msgs','Clock','builtin_interfaces::msg::Time clock;',[T],doc=ros+'\nPublished on /clock by the simulator (use_sim_time convention).')

# ---- swarmsight_msgs ----
S='swarmsight_msgs'
w(S,'DroneState','''std_msgs::msg::Header header;
uint32 drone_id;
uint64 seq;
geometry_msgs::msg::Pose pose;
geometry_msgs::msg::Vector3 velocity;
double yaw;
double flight_yaw;
boolean can_lead;''',[H,'geometry_msgs/msg/Pose','geometry_msgs/msg/Vector3'],doc='''One drone's shared state on /swarm/states (best effort, keep last, 10-30 Hz, lifespan).
header.stamp: VIO time of the pose; header.frame_id: "drone_<id>/odom" (the drone's VIO world W).
pose: raw VIO pose of body B (FLU) in W [m]; velocity: v_WB in W [m/s].
yaw: current yaw of B in W [rad, (-pi, pi]]; flight_yaw: the heading the flight controller wants when
not observing [rad]. seq: per-drone counter, to spot drops and reordering.''')
w(S,'Detection','''int32 target_id;
geometry_msgs::msg::Point position_body;
double covariance[9];
float confidence;
uint32 box_x;
uint32 box_y;
uint32 box_width;
uint32 box_height;''',['geometry_msgs/msg/Point'],doc='''One detected drone. target_id: the id if known (association prior), -1 = anonymous.
position_body: p_BT_B, target T relative to the observer's body B (FLU) [m].
covariance: row-major 3x3 of position_body [m^2]. confidence in [0, 1].
box_*: the bounding box in the depth image [px] (0 size when produced from geometry).''')
w(S,'DetectionArray','''std_msgs::msg::Header header;
uint32 observer_id;
uint64 seq;
sequence<swarmsight_msgs::msg::Detection> detections;''',[H,'swarmsight_msgs/msg/Detection'],doc='''All drones seen in one image, on /swarm/detections (reliable, bounded history).
header.stamp: the IMAGE time (the filter looks up VIO poses at this time); frame_id "drone_<id>/base_link".''')
w(S,'ObservationTask','''std_msgs::msg::Header header;
uint64 task_id;
uint32 leader_id;
uint64 leader_term;
uint32 observer_id;
uint32 target_id;
double desired_yaw;
double turn_time;
double hold_time;
geometry_msgs::msg::Point target_position;
boolean partial;
builtin_interfaces::msg::Time expires;''',[H,T,'geometry_msgs/msg/Point'],doc='''A yaw command for mutual observation, leader -> observer, on /swarm/observation_tasks
(reliable, lifespan: a stale task dies on a lossy link).
desired_yaw [rad, (-pi, pi]] in the observer's VIO world W; turn_time = 2|dpsi|/omega [s]; hold_time [s].
target_position: where the observer should expect the target, in the observer's W [m].
partial: the 95% ellipse is wider than the FoV (centred instead). expires: do not start after this time.''')
w(S,'TaskStatus','''std_msgs::msg::Header header;
uint64 task_id;
uint32 leader_id;
uint64 leader_term;
uint32 observer_id;
uint32 target_id;
uint8 status;
uint8 reason;
string detail;''',[H],doc='''Observer -> leader, on /swarm/task_status (reliable, bounded history).''',
 consts=['uint8 ACCEPTED = 1','uint8 REJECTED = 2','uint8 DONE = 3','uint8 ABORTED = 4',
         'uint8 REASON_NONE = 0','uint8 REASON_SAFETY = 1','uint8 REASON_VISIBILITY = 2','uint8 REASON_BUSY = 3','uint8 REASON_STALE = 4','uint8 REASON_SUPERSEDED = 5'])
w(S,'DroneDrift','''uint32 drone_id;
geometry_msgs::msg::Vector3 drift;
double covariance[9];''',['geometry_msgs/msg/Vector3'],doc='''Drift of one drone: d = p_vio - p_true in its W [m]; covariance row-major 3x3 [m^2].
Corrected position = p_vio - drift.''')
w(S,'DriftEstimate','''std_msgs::msg::Header header;
uint32 leader_id;
uint64 leader_term;
uint64 seq;
sequence<swarmsight_msgs::msg::DroneDrift> drifts;''',[H,'swarmsight_msgs/msg/DroneDrift'],doc='''The leader's current estimate for every drone, on /swarm/drift (reliable, transient local, keep last 1).''')
w(S,'FilterSnapshot','''std_msgs::msg::Header header;
uint32 leader_id;
uint64 leader_term;
uint64 seq;
sequence<uint32> drone_ids;
sequence<double> drift;
sequence<double> covariance_upper;
sequence<double> last_time;
sequence<double> last_position;
sequence<uint64> counters;''',[H],doc='''Full filter state for failover, on /swarm/filter_snapshot (reliable, transient local, ~1 Hz,
flow-controlled). drift: 3n [m]; covariance_upper: upper triangle of P row by row, 3n(3n+1)/2 [m^2];
last_time / last_position: per drone, the last propagation (sim/system time [s], VIO position 3 each [m]),
so a new leader propagates for the time and distance since. counters: filter counters (applied, rejected by reason).''')
w(S,'YawCommand','''std_msgs::msg::Header header;
uint32 drone_id;
double yaw;
double max_yaw_rate;
uint64 task_id;''',[H],doc='''Yaw set-point for the flight controller (on-board, /drone_<id>/yaw_command).
yaw [rad, (-pi, pi]] in the drone's VIO world W; max_yaw_rate [rad/s]; task_id 0 = follow the flight heading.''')
w(S,'LeaderState','''std_msgs::msg::Header header;
uint32 leader_id;
uint64 term;
sequence<uint32> members;''',[H],doc='''Announced by the active leader on /swarm/leader (reliable, transient local, keep last 1):
its id, its term (only grows) and the live members it sees.''')
w(S,'ComponentStatus','''std_msgs::msg::Header header;
uint32 drone_id;
string component_name;
boolean active;
sequence<string> counter_names;
sequence<uint64> counter_values;
string summary;''',[H],doc='''Periodic health of one component, on /swarm/status (best effort): drop counters by reason and a text summary.''')
