#!/usr/bin/python3
"""Every participant announcement (SPDP DATA(p) / DATA(p[UD])) on loopback, with its time.

A diagnostic for discovery on one host (issue 18: the Discovery Server runs of
the scaling study, docs/benchmarks.md). Captures with an AF_PACKET socket on
`lo` (root) and a classic BPF filter that keeps only the metatraffic of one
domain (the even ports 7410 + 250·d + 2k) and the ports given with --ports
(the discovery servers'), so the capturing process sees only discovery
datagrams, not the user data. For each SPDP DATA submessage (builtin writer
0x000100C2) it writes one CSV line:

  t_s, sender prefix, destination port, INFO_DST prefix (or -), sequence
  number, the participant it is about (the key: PID_KEY_HASH or
  PID_PARTICIPANT_GUID), alive | UD (PID_STATUS_INFO disposed/unregistered),
  and the swarmsight role/drone id of that participant if its user data says so.

Then `analyse` answers: which participants announced their own DATA(p) to
which port and how regularly (largest gap), and every DATA(p[UD]) a server
sent about another participant, with the time since that participant's last
own announcement to that server.

  scripts/spdp_trace.py capture --domain 121 --ports 37890,37891 --out spdp.csv -- <command...>
  scripts/spdp_trace.py analyse spdp.csv[.gz] --ports 37890,37891

Python standard library only.
"""
import argparse
import ctypes
import gzip
import os
import signal
import socket
import struct
import subprocess
import sys
import time
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wire_budget import submessage_header  # noqa: E402  (one RTPS submessage walker)

ETH_P_ALL = 0x0003
SO_ATTACH_FILTER = 26
SOL_PACKET = 263
PACKET_STATISTICS = 6
SKF_AD_PKTTYPE = 0xFFFFF000 + 4
PACKET_OUTGOING = 4
SPDP_WRITER = 0x000100C2
DATA, INFO_DST, INFO_SRC = 0x15, 0x0E, 0x0C


def bpf_program(lo, hi, extra_ports):
    """cBPF: IPv4 UDP to [lo, hi] with an even port or one of extra_ports; no outgoing copies."""
    ins = []

    def op(code, jt, jf, k):
        ins.append((code, jt, jf, k))

    # Jump targets are filled relative to the end: ACCEPT = len-2, DROP = len-1.
    body = []
    body.append(("ld_pkttype",))
    body.append(("jeq", PACKET_OUTGOING, "drop", None))
    body.append(("ldh", 12))
    body.append(("jeq", 0x0800, None, "drop"))
    body.append(("ldb", 23))
    body.append(("jeq", 17, None, "drop"))
    body.append(("ldxb_ip",))
    body.append(("ldh_x", 16))
    body.append(("jge", lo, None, "drop"))
    body.append(("jgt", hi, "drop", None))
    for p in extra_ports:
        body.append(("jeq", p, "accept", None))
    body.append(("and", 1))
    body.append(("jeq", 0, "accept", "drop"))
    n = len(body)
    accept, drop = n, n + 1

    def tgt(i, t):
        if t is None:
            return 0
        return (accept if t == "accept" else drop) - i - 1

    for i, b in enumerate(body):
        k = b[0]
        if k == "ld_pkttype":
            op(0x20, 0, 0, SKF_AD_PKTTYPE)
        elif k == "ldh":
            op(0x28, 0, 0, b[1])
        elif k == "ldb":
            op(0x30, 0, 0, b[1])
        elif k == "ldxb_ip":
            op(0xB1, 0, 0, 14)
        elif k == "ldh_x":
            op(0x48, 0, 0, b[1])
        elif k == "and":
            op(0x54, 0, 0, b[1])
        else:
            code = {"jeq": 0x15, "jge": 0x35, "jgt": 0x25}[k]
            op(code, tgt(i, b[2]), tgt(i, b[3]), b[1])
    op(0x06, 0, 0, 0x40000)  # accept
    op(0x06, 0, 0, 0)        # drop
    return ins


def attach(sock, ins):
    arr = (ctypes.c_ubyte * (8 * len(ins)))()
    for i, (code, jt, jf, k) in enumerate(ins):
        struct.pack_into("HBBI", arr, 8 * i, code, jt, jf, k & 0xFFFFFFFF)
    prog = struct.pack("HL", len(ins), ctypes.addressof(arr))
    sock.setsockopt(socket.SOL_SOCKET, SO_ATTACH_FILTER, prog)
    return arr  # keep alive


def plist(buf, off, end, le):
    out = {}
    fmt = "<HH" if le else ">HH"
    while off + 4 <= end:
        pid, ln = struct.unpack_from(fmt, buf, off)
        off += 4
        if pid == 0x0001:
            return out, off
        out.setdefault(pid & 0x3FFF, bytes(buf[off:off + ln]))
        off += ln
    return out, off


def spdp_records(payload):
    """SPDP DATA submessages of one RTPS datagram -> [(src, dst, seq, key, ud, user_data)]."""
    if len(payload) < 20 or payload[:4] != b"RTPS":
        return []
    src = bytes(payload[8:20])
    dst = None
    off = 20
    out = []
    while off + 4 <= len(payload):
        sid, flags, le, body, end, ln = submessage_header(payload, off)
        if sid == INFO_DST and end - body >= 12:
            dst = bytes(payload[body:body + 12])
        elif sid == INFO_SRC and end - body >= 20:
            src = bytes(payload[body + 8:body + 20])
        elif sid == DATA and end - body >= 20:
            wid = struct.unpack_from(">I", payload, body + 8)[0]
            if wid == SPDP_WRITER:
                u32 = "<I" if le else ">I"
                seq = (struct.unpack_from(u32, payload, body + 12)[0] << 32) | struct.unpack_from(
                    u32, payload, body + 16)[0]
                otiq = struct.unpack_from("<H" if le else ">H", payload, body + 2)[0]
                p = body + 4 + otiq
                key, ud, user = None, False, ""
                if flags & 0x02:
                    q, p = plist(payload, p, end, le)
                    if 0x0070 in q:
                        key = q[0x0070][:12]
                    if 0x0071 in q and q[0x0071][-1] & 0x03:
                        ud = True
                if (flags & 0x04 or flags & 0x08) and end - p >= 4:
                    rep = struct.unpack_from(">H", payload, p)[0]
                    ple = rep in (0x0003, 0x0001)
                    q, _ = plist(payload, p + 4, end, ple)
                    if 0x0050 in q:
                        key = q[0x0050][:12]
                    if 0x0070 in q and key is None:
                        key = q[0x0070][:12]
                    if 0x002C in q:
                        b = q[0x002C]
                        n = struct.unpack_from("<I" if ple else ">I", b, 0)[0]
                        text = b[4:4 + n].decode(errors="replace")
                        kv = dict(x.split("=", 1) for x in text.split(";") if "=" in x)
                        role, did = kv.get("swarmsight.role"), kv.get("swarmsight.drone_id")
                        if role:
                            user = role + ("" if role != "drone" or did is None else "_" + did)
                out.append((src, dst, seq, key, ud, user))
        if ln == 0:
            break
        off = end
    return out


def capture(a):
    cmd = a.cmd[1:] if a.cmd and a.cmd[0] == "--" else a.cmd
    base = 7400 + 250 * a.domain
    ports = [int(x) for x in a.ports.split(",") if x]
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 64 << 20)
    keep = attach(s, bpf_program(base, base + 249, [p for p in ports if p % 2]))
    s.bind(("lo", 0))
    s.settimeout(0.2)
    proc = subprocess.Popen(cmd) if cmd else None
    t_end = time.time() + a.duration if not cmd else None
    buf = bytearray(70000)
    mv = memoryview(buf)
    n_dgrams = 0
    with open(a.out, "w") as f:
        f.write("# t_s,src,dport,dst,seq,key,kind,user\n")
        stop = []
        # SIGINT / SIGTERM end the capture cleanly (the trailer line is written).
        signal.signal(signal.SIGINT, lambda *_: stop.append(1))
        signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
        while not stop:
            if proc is not None and proc.poll() is not None:
                break
            if t_end is not None and time.time() >= t_end:
                break
            try:
                n = s.recv_into(buf)
            except socket.timeout:
                continue
            t = time.time()
            if n < 14 + 28:
                continue
            u = 14 + (buf[14] & 0x0F) * 4
            dport = struct.unpack_from(">H", buf, u + 2)[0]
            n_dgrams += 1
            for src, dst, seq, key, ud, user in spdp_records(bytes(mv[u + 8:n])):
                f.write("%.6f,%s,%d,%s,%d,%s,%s,%s\n" % (t, src.hex(), dport, dst.hex() if dst else "-", seq,
                                                        key.hex() if key else "-", "UD" if ud else "alive", user))
        tp, drops = struct.unpack("II", s.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8))
        f.write("# datagrams %d kernel_packets %d kernel_drops %d\n" % (n_dgrams, tp, drops))
    del keep
    print("[spdp_trace] %d metatraffic datagrams, kernel drops %d" % (n_dgrams, drops), file=sys.stderr)
    return proc.wait() if proc else 0


def analyse(a):
    ports = [int(x) for x in a.ports.split(",") if x]
    rows = []
    names = {}
    opener = gzip.open if a.csv.endswith(".gz") else open
    with opener(a.csv, "rt") as f:
        for line in f:
            if line.startswith("#"):
                if "kernel_drops" in line:
                    print(line.strip())
                continue
            t, src, dport, dst, seq, key, kind, user = line.rstrip("\n").split(",")
            rows.append((float(t), src, int(dport), dst, int(seq), key, kind, user))
            if user and key != "-":
                names[key] = user
    if not rows:
        print("no SPDP data")
        return
    t0 = rows[0][0]
    servers = {}
    for t, src, dport, dst, seq, key, kind, user in rows:
        if src == key and dport in ports:
            servers.setdefault(dport, set())
    # Own announcements of each participant to each server port: times.
    own = defaultdict(list)
    for t, src, dport, dst, seq, key, kind, user in rows:
        if src == key and dport in ports and kind == "alive":
            own[(src, dport)].append(t)
    # The servers' prefixes: senders of DATA(p) about someone else.
    relays = defaultdict(int)
    for t, src, dport, dst, seq, key, kind, user in rows:
        if src != key:
            relays[src] += 1
    for i in range(4):
        names.setdefault("4453%02x5f4550524f53494d41" % i, "server_%d" % i)
    print("senders of relayed announcements (servers):", {names.get(k, k): v for k, v in relays.items()})
    print("\nown announcements to the server ports: count, largest gap [s], first/last [s after first datagram]")
    for (src, port), ts in sorted(own.items(), key=lambda x: (names.get(x[0][0], x[0][0]), x[0][1])):
        gaps = [b - a for a, b in zip(ts, ts[1:])]
        print("  %-22s -> %d: %4d  max gap %.2f  %.1f..%.1f" % (names.get(src, src[:16]), port, len(ts),
                                                               max(gaps) if gaps else 0, ts[0] - t0, ts[-1] - t0))
    # How far each server is behind: the first time it relayed each client's
    # DATA(p) to the others, after that client's first own announcement.
    print("\nfirst relay of each participant's DATA(p) by each server, after its first own announcement [s]:")
    first_own = {}
    for t, src, dport, dst, seq, key, kind, user in rows:
        if src == key and kind == "alive":
            first_own.setdefault(key, t)
    for srv in sorted(relays, key=lambda k: names.get(k, k)):
        lags = []
        firsts = {}
        for t, src, dport, dst, seq, key, kind, user in rows:
            if src == srv and key != srv and kind == "alive":
                firsts.setdefault(key, t)
        for key, t in firsts.items():
            if key in first_own:
                lags.append(t - first_own[key])
        lags.sort()
        if lags:
            print("  %-10s %d participants: median %.2f s, max %.2f s" % (names.get(srv, srv[:16]), len(lags),
                                                                        lags[len(lags) // 2], lags[-1]))
    # A removal is permanent if no server relays that participant alive again.
    print("\nDATA(p[UD]) about another participant (server removals), first copy per (sender, key, seq):")
    seen = set()
    for t, src, dport, dst, seq, key, kind, user in rows:
        if kind != "UD" or src == key:
            continue
        k = (src, key, seq)
        if k in seen:
            continue
        seen.add(k)
        last = {p: max([x for x in own.get((key, p), []) if x <= t], default=None) for p in ports}
        since = ", ".join("port %d: %s" % (p, "%.2f s" % (t - v) if v is not None else "never") for p, v in
                          last.items())
        again = [x[0] for x in rows if x[0] > t and x[1] != key and x[5] == key and x[6] == "alive"]
        print("  %.3f s  %s says %s is gone (seq %d); its last own announcement to %s before; %s" % (
            t - t0, names.get(src, src[:16]), names.get(key, key[:16]), seq, since,
            "relayed alive again %.2f s later" % (again[0] - t) if again else "never relayed alive again"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd_name", required=True)
    c = sub.add_parser("capture")
    c.add_argument("--domain", type=int, required=True)
    c.add_argument("--ports", default="", help="discovery servers' ports (comma-separated)")
    c.add_argument("--out", required=True)
    c.add_argument("--duration", type=float, default=0.0)
    c.add_argument("cmd", nargs=argparse.REMAINDER)
    n = sub.add_parser("analyse")
    n.add_argument("csv")
    n.add_argument("--ports", default="")
    a = ap.parse_args()
    if a.cmd_name == "capture":
        sys.exit(capture(a))
    analyse(a)


if __name__ == "__main__":
    main()
