// Opens a bag written by `swarmsight record` with Foxglove's own rosbag2
// reader (@foxglove/rosbag2 + @foxglove/rosbag2-web, sql.js) and decodes its
// messages with Foxglove's CDR decoder, as an independent check of the file
// format (docs/recording.md, "Compatibility"), for the sqlite3 storage (MCAP
// bags: mcap_reader_check.js). Not run by ctest; the packages are the pinned
// ones of tests/record/package-lock.json, which the record_npm_readers ctest
// fixture installs into build/npm_readers (`npm ci`):
//
//   NODE_PATH=build/npm_readers/node_modules node tests/record/foxglove_reader_check.js BAG_DIR
//
// Prints one JSON object: topics with types and counts as Foxglove sees them,
// the first /drone_*/odometry message decoded with Foxglove's built-in
// nav_msgs definitions, and /swarm/states decoded with the DroneState
// definition below (swarmsight_msgs is not built into Foxglove).
"use strict";
const fs = require("fs");
const path = require("path");
const { Rosbag2, ROS2_DEFINITIONS_ARRAY } = require("@foxglove/rosbag2");
const { SqliteSqljs } = require("@foxglove/rosbag2-web");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const { parse } = require("@foxglove/rosmsg");

// idl/swarmsight_msgs/msg/DroneState.idl as a ROS 2 .msg.
const DRONE_STATE = `
std_msgs/Header header
uint32 drone_id
uint64 seq
geometry_msgs/Pose pose
geometry_msgs/Vector3 velocity
float64 yaw
float64 flight_yaw
bool can_lead
uint32 vio_reset_count
`;

async function main() {
  const dir = process.argv[2];
  // sql.js would fetch() its wasm (Node has fetch): hand it the bytes instead.
  const wasm = require.resolve("@foxglove/sql.js/dist/sql-wasm.wasm");
  await SqliteSqljs.Initialize({ wasmBinary: fs.readFileSync(wasm) });
  const db3 = fs.readdirSync(dir).filter((f) => f.endsWith(".db3")).map((f) => path.join(dir, f));
  const bag = new Rosbag2(db3.map((f) => new SqliteSqljs(new Uint8Array(fs.readFileSync(f)))));
  await bag.open();
  const out = { files: db3.map((f) => path.basename(f)), topics: [] };
  const counts = await bag.messageCounts();
  for (const t of await bag.readTopics())
    out.topics.push({
      name: t.name,
      type: t.type,
      serializationFormat: t.serializationFormat,
      count: counts.get(t.name) ?? 0,
      qos: t.offeredQosProfiles.map((q) => ({ reliability: q.reliability, durability: q.durability })),
    });
  const range = await bag.timeRange();
  out.timeRange = range.map((r) => `${r.sec}.${String(r.nsec).padStart(9, "0")}`);

  const odomTopic = out.topics.find((t) => /^\/drone_\d+\/odometry$/.test(t.name) && t.count > 0);
  if (odomTopic) {
    for await (const m of bag.readMessages({ topics: [odomTopic.name] })) {
      out.odometry = { topic: m.topic.name, frame_id: m.value.header.frame_id, x: m.value.pose.pose.position.x };
      break;
    }
  }
  const defs = parse(DRONE_STATE, { ros2: true, skipTypeFixup: true });  // dependencies come from ROS2_DEFINITIONS_ARRAY
  const reader = new MessageReader([defs[0], ...ROS2_DEFINITIONS_ARRAY]);
  let decoded = 0;
  for await (const m of bag.readMessages({ topics: ["/swarm/states"], rawMessages: true })) {
    const s = reader.readMessage(m.data);
    if (decoded === 0)
      out.first_state = {
        drone_id: s.drone_id, seq: String(s.seq), frame_id: s.header.frame_id,
        stamp: `${s.header.stamp.sec}.${String(s.header.stamp.nsec ?? s.header.stamp.nanosec).padStart(9, "0")}`,
        position: [s.pose.position.x, s.pose.position.y, s.pose.position.z], yaw: s.yaw, can_lead: s.can_lead,
      };
    ++decoded;
  }
  out.states_decoded = decoded;
  await bag.close();
  console.log(JSON.stringify(out, null, 1));
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
