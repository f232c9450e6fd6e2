// The foxglove_bridge seen by clients nobody here wrote: Foxglove's own
// @foxglove/ws-protocol client (over the `ws` package) and
// @foxglove/rosmsg2-serialization decoding with ONLY the schema the server
// advertised. Then a second client that connects, subscribes to everything and
// never reads (its socket paused): the first client's message rate is measured
// alone and while the slow one lags. A third client beyond max_clients must be
// refused with an error status.
//
//   node foxglove_client_check.js ws://127.0.0.1:PORT MIN_MESSAGES WINDOW_S [live]
// `live`: against a launched flight (`swarmsight launch --foxglove`): the
// values are the flight's, so only their shape is checked (frames, finite
// positions, non-empty markers).
// Prints one JSON line with what it saw; exits 0 unless it could not run.
const net = require("net");
const crypto = require("crypto");
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

const [url, minArg, windowArg, modeArg] = process.argv.slice(2);
const LIVE = modeArg === "live";
const MIN = Number(minArg || 20);
const WINDOW_S = Number(windowArg || 3);
const ODOM = "/drone_0/odometry";
const MARKERS = "/swarm/markers";

const out = {
  serverInfo: null,
  subprotocol: null,
  channels: {},
  decoded: { [ODOM]: 0, [MARKERS]: 0 },
  checked: { [ODOM]: 0, [MARKERS]: 0 },
  errors: [],
  timeFrames: 0,
  lastTimeNs: null,
  firstReceiveNs: null,
  rateAlone: null,
  rateWithSlow: null,
  slowSubscribed: false,
  thirdClient: null,
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
function fail(msg) {
  out.errors.push(msg);
}

async function waitFor(pred, ms) {
  const t0 = Date.now();
  while (!pred()) {
    if (Date.now() - t0 > ms) return false;
    await sleep(20);
  }
  return true;
}

function checkOdom(m) {
  if (LIVE) {
    const p = m.pose.pose.position;
    const ok = m.child_frame_id === "drone_0/base_link" && [p.x, p.y, p.z].every(Number.isFinite) && m.pose.covariance.length === 36;
    if (!ok) fail("live odometry: " + JSON.stringify({ h: m.header, c: m.child_frame_id, p }));
    return ok;
  }
  // The test publishes x = 0.5 * stamp.sec, y = 1.25, frames swarm/odom -> drone_0/base_link.
  const ok =
    m.header.frame_id === "swarm/odom" &&
    m.child_frame_id === "drone_0/base_link" &&
    Math.abs(m.pose.pose.position.x - 0.5 * m.header.stamp.sec) < 1e-12 &&
    m.pose.pose.position.y === 1.25 &&
    m.pose.covariance.length === 36 &&
    m.pose.covariance[0] === 0.04 &&
    m.twist.twist.linear.x === 2.0;
  if (!ok) fail("odometry values: " + JSON.stringify({ h: m.header, p: m.pose.pose.position }));
  return ok;
}
function checkMarkers(a) {
  if (LIVE) {
    const ok = a.markers.length > 0 && a.markers.every((m) => m.ns.length > 0 && Number.isFinite(m.pose.position.x));
    if (!ok) fail("live markers: " + a.markers.length);
    return ok;
  }
  // The test publishes marker 0 with id k, ns fg_test, pose x = k, and a LINE_LIST of 4000 points (i, 2i, 3i).
  const m = a.markers[0];
  const pts = a.markers[1] ? a.markers[1].points : [];
  const ok =
    a.markers.length === 2 &&
    m.ns === "fg_test" &&
    m.pose.position.x === m.id &&
    m.header.frame_id === "swarm/odom" &&
    pts.length === 4000 &&
    pts[3999].x === 3999 &&
    pts[3999].z === 3 * 3999;
  if (!ok) fail("marker values: " + JSON.stringify({ n: a.markers.length, ns: m && m.ns, id: m && m.id }));
  return ok;
}

// A WebSocket client that never reads: handshake by hand, subscribe, pause the socket.
function slowClient(port, channelIds) {
  return new Promise((resolve, reject) => {
    const s = net.connect(port, "127.0.0.1");
    const key = crypto.randomBytes(16).toString("base64");
    let head = "";
    s.on("error", reject);
    s.on("connect", () =>
      s.write(
        `GET / HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
          `Sec-WebSocket-Key: ${key}\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n`,
      ),
    );
    const onData = (d) => {
      head += d.toString("latin1");
      if (!head.includes("\r\n\r\n")) return;
      s.off("data", onData);
      if (!head.startsWith("HTTP/1.1 101")) return reject(new Error("slow client handshake: " + head.split("\r\n")[0]));
      const text = JSON.stringify({
        op: "subscribe",
        subscriptions: channelIds.map((id, i) => ({ id: 100 + i, channelId: id })),
      });
      const payload = Buffer.from(text);
      const mask = crypto.randomBytes(4);
      const hdr =
        payload.length < 126
          ? Buffer.from([0x81, 0x80 | payload.length])
          : Buffer.from([0x81, 0x80 | 126, payload.length >> 8, payload.length & 0xff]);
      const masked = Buffer.from(payload.map((b, i) => b ^ mask[i % 4]));
      s.write(Buffer.concat([hdr, mask, masked]));
      s.pause(); // never read again: the kernel buffers fill, then the server's queue for it
      resolve(s);
    };
    s.on("data", onData);
  });
}

async function main() {
  const port = Number(new URL(url).port);
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  ws.on("upgrade", (res) => (out.subprotocol = res.headers["sec-websocket-protocol"] || null));
  const client = new FoxgloveClient({ ws });
  const readers = new Map(); // subscription id -> { topic, reader }
  const counts = { [ODOM]: 0 };
  let closed = false;
  client.on("serverInfo", (i) => (out.serverInfo = i));
  client.on("error", (e) => fail("client error: " + e.message));
  client.on("close", () => (closed = true));
  client.on("status", (s) => fail("status: " + JSON.stringify(s)));
  client.on("time", ({ timestamp }) => {
    out.timeFrames++;
    out.lastTimeNs = timestamp.toString();
  });
  client.on("advertise", (channels) => {
    for (const c of channels) {
      out.channels[c.topic] = { id: c.id, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding };
      if (c.topic === ODOM || c.topic === MARKERS) {
        try {
          const reader = new MessageReader(parse(c.schema, { ros2: true }));
          readers.set(client.subscribe(c.id), { topic: c.topic, reader });
        } catch (e) {
          fail(`schema of ${c.topic}: ${e.message}`);
        }
      }
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const r = readers.get(subscriptionId);
    if (!r) return fail("message for unknown subscription " + subscriptionId);
    if (out.firstReceiveNs === null) out.firstReceiveNs = timestamp.toString();
    let m;
    try {
      m = r.reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    } catch (e) {
      return fail(`decode ${r.topic}: ${e.message}`);
    }
    out.decoded[r.topic]++;
    if (r.topic === ODOM) {
      counts[ODOM]++;
      if (checkOdom(m)) out.checked[ODOM]++;
    } else if (checkMarkers(m)) out.checked[MARKERS]++;
  });

  const got = await waitFor(() => out.decoded[ODOM] >= MIN && out.decoded[MARKERS] >= MIN, 30000);
  if (!got) fail(`fewer than ${MIN} messages of each within 30 s`);
  if (got) {
    const rate = async () => {
      const n0 = counts[ODOM];
      await sleep(WINDOW_S * 1000);
      return (counts[ODOM] - n0) / WINDOW_S;
    };
    out.rateAlone = await rate();
    const ids = Object.values(out.channels).map((c) => c.id);
    const slow = await slowClient(port, ids).catch((e) => fail(e.message));
    out.slowSubscribed = !!slow;
    await sleep(1000); // its buffers fill
    out.rateWithSlow = await rate();
    // A third client (max_clients = 2): refused with an error status, then closed.
    out.thirdClient = await new Promise((resolve) => {
      const c3 = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
      const seen = { status: null, closed: false, serverInfo: false };
      c3.on("status", (s) => (seen.status = s));
      c3.on("serverInfo", () => (seen.serverInfo = true));
      c3.on("error", () => {});
      c3.on("close", () => {
        seen.closed = true;
        resolve(seen);
      });
      setTimeout(() => resolve(seen), 5000);
    });
    if (slow) slow.destroy();
  }
  if (closed) fail("the first client was closed by the server");
  client.close();
  console.log(JSON.stringify(out));
  process.exit(0);
}

main().catch((e) => {
  console.log(JSON.stringify({ fatal: e.stack || String(e) }));
  process.exit(1);
});
