#!/usr/bin/python3
"""Bytes each DDS topic puts on the wire, measured at the socket (issue 18, item 3).

Captures every UDP datagram on the loopback interface whose destination port
lies in one DDS domain's port block (Fast DDS: 7400 + 250*domain ...+249)
with an AF_PACKET socket (root; no tcpdump/tshark needed, Debian's Fast DDS
has no statistics module), while a command runs, and attributes every RTPS
submessage to a topic and a sending participant:

* writer/reader GUIDs -> topic names from the SEDP announcements in the same
  capture (DATA(w)/DATA(r): PID_ENDPOINT_GUID + PID_TOPIC_NAME), builtin
  entities -> "discovery: SPDP|SEDP|WLP";
* participant GUID prefixes -> "drone_<id>" / "sim" / "tool" from the SPDP
  USER_DATA every swarmsight participant announces (swarmsight.role, drone_id);
* DATA / DATA_FRAG / GAP / HEARTBEAT(_FRAG) count for the writer's topic,
  ACKNACK / NACK_FRAG for the reader's; INFO_TS / INFO_DST for the topic of
  the submessage they precede; the datagram's IPv4 + UDP + RTPS headers
  (20 + 8 + 20 bytes) are shared among its topics by their submessage bytes.

Two totals per topic: `bytes` = every datagram as sent (loopback unicast:
one copy per remote reader locator, probes to unused ports included), and
`unique` = each DATA/DATA_FRAG sample, HEARTBEAT and GAP counted once however
many readers it was sent to (copies within 50 ms of the first are one send; a
periodic re-announcement or a repair later is a new one), every ACKNACK (what one broadcast/multicast
transmission per sample on a shared radio would carry, headers included). Radio MAC/PHY overhead is not modelled.

Usage (root):
  scripts/wire_budget.py --domain 77 --out wire.json -- \\
      build/bin/swarmsight launch config/scenarios/line4.yaml --mode active --domain 77 --speed 1 --out /tmp/l4
The rates are bytes per wall second over the window in which the drones'
/swarm/states flowed (first to last state sample); with --speed k the
sim-time topics run k times faster than in flight: measure with --speed 1.
"""
import argparse
import json
import socket
import struct
import subprocess
import sys
import time
from collections import defaultdict

ETH_P_ALL = 0x0003
PACKET_OUTGOING = 4
SOL_PACKET = 263
PACKET_STATISTICS = 6

# Builtin entity ids (RTPS 2.x, 9.3.1.3-4)
BUILTIN = {
    0x000100C2: "discovery: SPDP", 0x000100C7: "discovery: SPDP",
    0x000003C2: "discovery: SEDP", 0x000003C7: "discovery: SEDP",
    0x000004C2: "discovery: SEDP", 0x000004C7: "discovery: SEDP",
    0x000200C2: "discovery: WLP", 0x000200C7: "discovery: WLP",
}
SEDP_PUB_WRITER, SEDP_SUB_WRITER, SPDP_WRITER = 0x000003C2, 0x000004C2, 0x000100C2

DATA, DATA_FRAG, HEARTBEAT, HEARTBEAT_FRAG, GAP = 0x15, 0x16, 0x07, 0x13, 0x08
ACKNACK, NACK_FRAG = 0x06, 0x12
INFO_TS, INFO_DST, INFO_SRC, PAD = 0x09, 0x0E, 0x0C, 0x01


def submessage_header(payload, off):
    """The RTPS submessage at `off`: (id, flags, little endian?, body start, end, length; 0 = to the end)."""
    sid, flags = payload[off], payload[off + 1]
    le = flags & 1
    ln = struct.unpack_from("<H" if le else ">H", payload, off + 2)[0]
    body = off + 4
    end = len(payload) if ln == 0 else min(len(payload), body + ln)
    return sid, flags, le, body, end, ln


def parse_plist(buf, off, end):
    """RTPS parameter list with its 4-byte encapsulation header -> {pid: [bytes]}."""
    if end - off < 4:
        return {}
    rep = struct.unpack_from(">H", buf, off)[0]
    le = rep in (0x0003, 0x0001)
    fmt = "<HH" if le else ">HH"
    off += 4
    out = defaultdict(list)
    while off + 4 <= end:
        pid, ln = struct.unpack_from(fmt, buf, off)
        off += 4
        if pid == 0x0001:  # sentinel
            break
        out[pid & 0x3FFF].append((bytes(buf[off:off + ln]), le))
        off += ln
    return out


def cdr_string(b, le):
    n = struct.unpack_from("<I" if le else ">I", b, 0)[0]
    return b[4:4 + n].rstrip(b"\0").decode(errors="replace")


class Attribution:
    def __init__(self):
        self.topic_of = {}        # (prefix, entity id) -> topic name
        self.who = {}             # prefix -> label
        self.bytes = defaultdict(float)   # (label, topic) -> bytes as sent
        self.unique = defaultdict(float)  # (label, topic) -> bytes counted once per sample (fragment)
        self.samples = defaultdict(int)   # (label, topic) -> distinct samples (DATA) seen
        self.seen = {}
        self.unknown = defaultdict(float)
        self.datagrams = 0
        self.states_first = None
        self.states_last = None
        self.pending = []  # datagrams with GUIDs not yet known (SEDP came later): re-attributed at the end

    def label(self, prefix):
        return self.who.get(prefix, "?" + prefix.hex()[:8])

    def learn(self, src, wid, buf, poff, pend):
        pl = parse_plist(buf, poff, pend)
        if wid == SPDP_WRITER:
            ud = pl.get(0x002C)
            if ud:
                b, le = ud[0]
                n = struct.unpack_from("<I" if le else ">I", b, 0)[0]
                text = b[4:4 + n].decode(errors="replace")
                kv = dict(x.split("=", 1) for x in text.split(";") if "=" in x)
                role, did = kv.get("swarmsight.role"), kv.get("swarmsight.drone_id")
                if role == "drone":
                    self.who[src] = "drone_" + did
                elif role:
                    self.who.setdefault(src, role + ("" if did is None else "_" + did) + "#" + src.hex()[-4:])
        elif wid in (SEDP_PUB_WRITER, SEDP_SUB_WRITER):
            g, t = pl.get(0x005A), pl.get(0x0005)
            if g and t:
                guid = g[0][0]
                self.topic_of[(guid[:12], struct.unpack(">I", guid[12:16])[0])] = cdr_string(*t[0])

    def topic(self, prefix, eid):
        if eid in BUILTIN:
            return BUILTIN[eid]
        if (eid & 0xC0) == 0xC0:
            return "discovery: other builtin"
        return self.topic_of.get((prefix, eid))

    def datagram(self, t, payload):
        """One UDP payload; returns False when it is not RTPS."""
        if len(payload) < 20 or payload[:4] != b"RTPS":
            return False
        self.datagrams += 1
        src = bytes(payload[8:20])
        dst = None
        off = 20
        parts = []   # [kind, key, nbytes, unique_key] ; key = (prefix, eid, is_reader)
        carry = 0    # INFO_* bytes waiting for the next submessage
        while off + 4 <= len(payload):
            sid, flags, le, body, end, ln = submessage_header(payload, off)
            size = end - off
            u32 = "<I" if le else ">I"
            if sid in (INFO_TS, INFO_DST, INFO_SRC, PAD):
                if sid == INFO_DST and end - body >= 12:
                    dst = bytes(payload[body:body + 12])
                if sid == INFO_SRC and end - body >= 20:
                    src = bytes(payload[body + 8:body + 20])
                carry += size
            elif sid in (DATA, DATA_FRAG, HEARTBEAT, HEARTBEAT_FRAG, GAP, ACKNACK, NACK_FRAG):
                hdr = body + (4 if sid in (DATA, DATA_FRAG) else 0)
                rid = struct.unpack_from(">I", payload, hdr)[0]
                wid = struct.unpack_from(">I", payload, hdr + 4)[0]
                if sid in (ACKNACK, NACK_FRAG):
                    key = (src, rid)  # the reader (sender) side
                else:
                    key = (src, wid)
                # Unique key: the same sample / heartbeat / gap sent to k readers counts once.
                if sid in (ACKNACK, NACK_FRAG):
                    ukey = ("ack", object())  # a reader's reply to one writer: always its own
                elif sid == HEARTBEAT:
                    ukey = ("hb", src, wid, struct.unpack_from(u32, payload, hdr + 24)[0])
                elif sid == HEARTBEAT_FRAG:
                    ukey = ("hbf", src, wid, struct.unpack_from(u32, payload, hdr + 20)[0])
                elif sid == GAP:
                    ukey = ("gap", src, wid, struct.unpack_from(u32, payload, hdr + 8)[0],
                            struct.unpack_from(u32, payload, hdr + 12)[0])
                if sid in (DATA, DATA_FRAG):
                    hi = struct.unpack_from(u32, payload, hdr + 8)[0]
                    lo = struct.unpack_from(u32, payload, hdr + 12)[0]
                    sn = (hi << 32) | lo
                    frag = struct.unpack_from(u32, payload, hdr + 16)[0] if sid == DATA_FRAG else 0
                    ukey = ("data", src, wid, sn, frag)
                    if sid == DATA and wid in (SPDP_WRITER, SEDP_PUB_WRITER, SEDP_SUB_WRITER):
                        otiq = struct.unpack_from("<H" if le else ">H", payload, body + 2)[0]
                        p = body + 4 + otiq
                        if flags & 0x02:  # inline QoS: skip the parameter list
                            q = p
                            while q + 4 <= end:
                                pid, l2 = struct.unpack_from("<HH" if le else ">HH", payload, q)
                                q += 4 + (l2 if pid != 1 else 0)
                                if pid == 1:
                                    break
                            p = q
                        if flags & 0x04:
                            self.learn(src, wid, payload, p, end)
                parts.append([key, size + carry, ukey])
                carry = 0
            else:
                carry += size
            if ln == 0:
                break
            off = end
        if not parts:
            return True
        overhead = 20 + 8 + 20 + carry
        total = sum(p[1] for p in parts)
        self.pending.append((t, src, [(k, n + overhead * n / total, u) for k, n, u in parts]))
        return True

    def finish(self):
        per_sec = defaultdict(lambda: defaultdict(float))
        for t, src, parts in self.pending:
            who = self.label(src)
            for key, n, ukey in parts:
                topic = self.topic(key[0], key[1]) or "unknown (endpoint not announced in the capture)"
                self.bytes[(who, topic)] += n
                if topic == "rt/swarm/states" and who.startswith("drone_"):
                    self.states_first = t if self.states_first is None else min(self.states_first, t)
                    self.states_last = t if self.states_last is None else max(self.states_last, t)
                # A copy within 50 ms of the first copy of the same key belongs to the
                # same send (one per reader locator); later = a new transmission
                # (periodic SPDP announcement, reliable repair).
                if ukey is not None and (ukey not in self.seen or t - self.seen[ukey] > 0.05):
                    self.seen[ukey] = t
                    self.unique[(who, topic)] += n
                    if ukey[0] == "data" and ukey[4] in (0, 1):
                        self.samples[(who, topic)] += 1
                per_sec[int(t)][who] += n
        return per_sec


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--out", required=True, help="JSON result")
    ap.add_argument("--duration", type=float, default=0.0, help="capture this long instead of running a command")
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.cmd[1:] if a.cmd and a.cmd[0] == "--" else a.cmd
    lo_port, hi_port = 7400 + 250 * a.domain, 7400 + 250 * a.domain + 249

    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 64 << 20)
    s.bind(("lo", 0))
    s.settimeout(0.2)
    proc = subprocess.Popen(cmd) if cmd else None
    t_end = time.time() + a.duration if not cmd else None
    att = Attribution()
    t0 = time.time()
    ipv4_udp_other_domains = 0
    buf = bytearray(70000)
    mv = memoryview(buf)
    while True:
        if proc is not None and proc.poll() is not None:
            break
        if t_end is not None and time.time() >= t_end:
            break
        try:
            n, addr = s.recvfrom_into(buf)
        except socket.timeout:
            continue
        if addr[2] == PACKET_OUTGOING:  # loopback: each packet is seen leaving and arriving
            continue
        # Loopback frames carry a 14-byte Ethernet header.
        if n < 14 + 28 or buf[12] != 0x08 or buf[13] != 0x00:
            continue
        ihl = (buf[14] & 0x0F) * 4
        if buf[14 + 9] != 17:  # UDP
            continue
        u = 14 + ihl
        dport = struct.unpack_from(">H", buf, u + 2)[0]
        if not lo_port <= dport <= hi_port:
            ipv4_udp_other_domains += 1
            continue
        att.datagram(time.time() - t0, bytes(mv[u + 8:n]))
    stats = s.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8)
    tp_packets, tp_drops = struct.unpack("II", stats)
    rc = proc.wait() if proc else 0
    per_sec = att.finish()
    t_a, t_b = att.states_first, att.states_last
    window = (t_b - t_a) if t_a is not None and t_b is not None and t_b > t_a else time.time() - t0
    rows = []
    for (who, topic), b in sorted(att.bytes.items()):
        rows.append({"sender": who, "topic": topic, "bytes": b, "bytes_per_s": b / window,
                     "unique_bytes_per_s": att.unique.get((who, topic), 0.0) / window,
                     "samples_per_s": att.samples.get((who, topic), 0) / window})
    res = {"domain": a.domain, "command": cmd, "exit_code": rc, "capture_s": time.time() - t0,
           "window_s": window, "window": [t_a, t_b], "datagrams": att.datagrams,
           "kernel_packets": tp_packets, "kernel_drops": tp_drops,
           "participants": att.who, "rows": rows,
           "per_second": {str(k): v for k, v in sorted(per_sec.items())}}
    res["participants"] = {k.hex(): v for k, v in att.who.items()}
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    # A table per sender: the drones' own traffic is what a radio carries.
    print(f"capture {res['capture_s']:.1f} s, window (drones' states flowing) {window:.1f} s, "
          f"{att.datagrams} datagrams, kernel drops {tp_drops}")
    by_sender = defaultdict(list)
    for r in rows:
        by_sender[r["sender"]].append(r)
    for who in sorted(by_sender):
        tot = sum(r["bytes_per_s"] for r in by_sender[who])
        utot = sum(r["unique_bytes_per_s"] for r in by_sender[who])
        print(f"\n{who}: {tot / 1000:.2f} kB/s as sent, {utot / 1000:.2f} kB/s of unique samples")
        for r in sorted(by_sender[who], key=lambda r: -r["bytes_per_s"]):
            print(f"  {r['topic']:<44} {r['bytes_per_s'] / 1000:9.3f} kB/s  unique {r['unique_bytes_per_s'] / 1000:8.3f}"
                  f"  {r['samples_per_s']:7.1f} samples/s")
    return rc


if __name__ == "__main__":
    sys.exit(main())
