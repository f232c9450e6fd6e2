#!/usr/bin/python3
"""Scaling study of real containers on loopback (issue 18, item 2).

For each N and each discovery mode, flies an N-drone scenario of the swarm100
family (config/scenarios/swarm100.yaml with `drones: N` and a square grid of
ceil(sqrt(N)) columns; geometric detections) with `swarmsight launch` — the
simulator container plus one REAL drone container per drone with the
launcher's drone components (active mode: leader_election, drift_estimator,
localization_corrector, yaw_planner, local_mapper, observation_executor,
state_publisher) — and measures, per point:

* start-up: spawn -> every drone follows the same leader (the time of the last
  drone's "following drone_X" / "this drone is leader" log line), spawn ->
  "swarm operational" (the simulator's start gate: one leader agreed by every
  drone, the leader's filter holds every drone, every drone has accepted a
  drift estimate), and each container's "discovery knew all K peers (t s after
  start)" summary (or INCOMPLETE);
* steady phase (a window of --window wall seconds that starts --settle s after
  the swarm is operational): CPU seconds per second and RSS (VmRSS, RssAnon)
  of every process from /proc/<pid>, and the packets/s and bytes/s on `lo`
  from /proc/net/dev, plus the same split by an nftables counter table into
  discovery (the domain's metatraffic ports 7410+250d+2k, SPDP/SEDP/WLP, and
  the discovery servers' ports) and user data (7411+250d+2k);
* detection -> drift latency at every drone: the drift_estimator's
  `latency_trace` (for each drift message sent after a fused frame: term, seq
  and the DDS source timestamp at which the simulator wrote the newest frame
  fused into it) joined with every drone's localization_corrector
  `latency_trace` (term, seq, wall time of reception), all on the one system
  clock of this host; p50/p99 over every (message, drone) pair of the window.

Discovery modes: `simple` (the runtime's unicast SPDP with the probe range
sized from the swarm) and `server` (two `fast-discovery-server`s started by
this script, primary -i 0 and backup -i 1 — a plain SERVER; `--server-backup
1` starts it -b, a Fast DDS BACKUP server, which removed live clients in the
study: docs/networking.md, "Discovery Server" — and every container a client
of both through `swarmsight launch --discovery-servers`). `--dds-lease S`
passes `launch --dds-lease` (every container's participant lease);
`--spdp-trace` captures every participant announcement of a point
(scripts/spdp_trace.py); `--drone-nice N` passes `launch --drone-nice`
(the drone containers N nicer than the simulator: swarm100 on 2 cores).

Each point runs at nice 0 inside the measurement lock (fcntl.flock on
/tmp/swarmsight-measure.lock, as `flock` does) and records /proc/loadavg
before and after. Root is needed for the nftables counters (without root they
are skipped).

  /usr/bin/python3 scripts/scale_study.py run --n 4,8,16,32 --discovery simple,server \\
      --speed 1 --distance 40 --out out/scale
  /usr/bin/python3 scripts/scale_study.py report out/scale/results.json \\
      --figures docs/figures --md out/scale/table.md

Python standard library only; the plots are SVG written by hand.
"""
import argparse
import fcntl
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

LOCK = "/tmp/swarmsight-measure.lock"
CLK = os.sysconf("SC_CLK_TCK")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def loadavg():
    with open("/proc/loadavg") as f:
        return f.read().split()[:3]


def lo_counters():
    with open("/proc/net/dev") as f:
        for line in f:
            if line.strip().startswith("lo:"):
                v = line.split(":", 1)[1].split()
                return {"rx_bytes": int(v[0]), "rx_packets": int(v[1])}
    return None


def proc_cpu(pid):
    """utime + stime of a process [s], None if gone."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            s = f.read()
        fields = s[s.rindex(")") + 2:].split()
        return (int(fields[11]) + int(fields[12])) / CLK
    except (OSError, ValueError, IndexError):
        return None


def proc_mem(pid):
    out = {}
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                for k in ("VmRSS:", "RssAnon:", "VmHWM:", "Threads:"):
                    if line.startswith(k):
                        out[k[:-1]] = int(line.split()[1])
    except OSError:
        return None
    return out


# ---- nftables counters: discovery vs user data ports ----------------------

NFT_TABLE = "swarmsight_scale_study"


def nft(cmd, check=True):
    return subprocess.run(["nft"] + cmd, capture_output=True, text=True, check=check)


def nft_setup(domain, ds_ports):
    if os.geteuid() != 0:
        return False
    base = 7400 + 250 * domain
    meta = ",".join(str(base + 10 + 2 * k) for k in range(120))
    user = ",".join(str(base + 11 + 2 * k) for k in range(120))
    nft(["delete", "table", "inet", NFT_TABLE], check=False)
    rules = [
        "add table inet %s" % NFT_TABLE,
        "add chain inet %s out { type filter hook output priority 0 ; policy accept ; }" % NFT_TABLE,
        "add rule inet %s out oifname lo udp dport { %s } counter comment \"meta\"" % (NFT_TABLE, meta),
        "add rule inet %s out oifname lo udp dport { %s } counter comment \"user\"" % (NFT_TABLE, user),
    ]
    if ds_ports:
        p = ",".join(str(x) for x in ds_ports)
        rules.append("add rule inet %s out oifname lo udp dport { %s } counter comment \"ds\"" % (NFT_TABLE, p))
    for r in rules:
        subprocess.run(["nft", r], check=True)
    return True


def nft_read():
    r = nft(["-j", "list", "table", "inet", NFT_TABLE], check=False)
    if r.returncode != 0:
        return None
    out = {}
    for item in json.loads(r.stdout).get("nftables", []):
        rule = item.get("rule")
        if not rule:
            continue
        name = rule.get("comment")
        for e in rule.get("expr", []):
            if "counter" in e:
                out[name] = {"packets": e["counter"]["packets"], "bytes": e["counter"]["bytes"]}
    return out


def nft_teardown():
    nft(["delete", "table", "inet", NFT_TABLE], check=False)


# ---- scenario ---------------------------------------------------------------


def write_scenario(path, n, trace_dir, start_timeout_s=None):
    """swarm100.yaml with n drones in a square grid, and the latency traces on."""
    with open(os.path.join(ROOT, "config/scenarios/swarm100.yaml")) as f:
        text = f.read()
    cols = int(math.ceil(math.sqrt(n)))
    text = re.sub(r"^name: .*$", "name: scale%d" % n, text, count=1, flags=re.M)
    text = re.sub(r"^description: .*$",
                  "description: %d drones in a %d-column grid 2 m apart (swarm100 family, scale study)" % (n, cols),
                  text, count=1, flags=re.M)
    text = re.sub(r"^drones: .*$", "drones: %d" % n, text, count=1, flags=re.M)
    text = re.sub(r"^  columns: .*$", "  columns: %d" % cols, text, count=1, flags=re.M)
    text += ("\ncomponents:\n"
             "  drift_estimator: {latency_trace: \"%s/leader_{id}.csv\"}\n"
             "  localization_corrector: {latency_trace: \"%s/drift_rx_{id}.csv\"}\n" % (trace_dir, trace_dir))
    if start_timeout_s:
        # The simulator's wait for an operational swarm (wall time; 60 s by
        # default): the flight itself is unchanged.
        text += "  world_sim: {start_timeout_s: %g}\n" % start_timeout_s
    with open(path, "w") as f:
        f.write(text)


# ---- log parsing ------------------------------------------------------------

TS = re.compile(r"^\[(\d\d):(\d\d):(\d\d)\.(\d\d\d)\]")


def log_time(line, day0):
    """Wall time of a "[HH:MM:SS.mmm]" log line, on the day of `day0` (UTC)."""
    m = TS.match(line)
    if not m:
        return None
    h, mi, s, ms = (int(x) for x in m.groups())
    t = day0 - (day0 % 86400) + h * 3600 + mi * 60 + s + ms / 1000.0
    if t < day0 - 43200:
        t += 86400
    return t


def parse_drone_log(path, t_spawn, t_op):
    """The drone's leader changes (leader_election lines) and its discovery summary.

    leader_line_s: spawn -> its last leader change before the swarm was
    operational (t_op; every line if None); leader: whom it followed then
    ("self" = it led); leader_changes: every change line before t_op."""
    r = {"leader_line_s": None, "leader": None, "discovery": None, "discovery_complete_s": None,
         "leader_changes": [], "first_leader_line_s": None}
    try:
        with open(path, errors="replace") as f:
            for line in f:
                if ".leader_election] [info]" in line and ("following drone_" in line or "became leader" in line
                                                          or "step" in line):
                    t = log_time(line, t_spawn)
                    if t is not None and (t_op is None or t <= t_op):
                        m = re.search(r"following drone_(\d+)", line)
                        r["leader_line_s"] = t - t_spawn
                        if r["first_leader_line_s"] is None:
                            r["first_leader_line_s"] = t - t_spawn
                        r["leader"] = int(m.group(1)) if m else ("self" if "became leader" in line else None)
                        r["leader_changes"].append("%.2f %s" % (t - t_spawn, line.split("] ", 3)[-1].strip()))
                if "[info] loaded component" in line or "running" in line and line.startswith("swarmsight container"):
                    t = log_time(line, t_spawn)
                    if t is not None:
                        r["loaded_s"] = t - t_spawn
                m = re.search(r"container: discovery (knew all (\d+) peers \(([\d.]+) s after start\)|knew at most .*)",
                              line)
                if m and line.startswith("summary"):
                    r["discovery"] = m.group(1)
                    if m.group(3):
                        r["discovery_complete_s"] = float(m.group(3))
    except OSError:
        pass
    return r


def percentile(xs, p):
    if not xs:
        return None
    xs = sorted(xs)
    k = (len(xs) - 1) * p / 100.0
    lo, hi = int(math.floor(k)), int(math.ceil(k))
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def latencies(trace_dir, t_begin, t_end):
    """detection written by the simulator -> drift received at each drone [s]."""
    sent = {}
    for name in os.listdir(trace_dir):
        if name.startswith("leader_") and name.endswith(".csv"):
            with open(os.path.join(trace_dir, name)) as f:
                for line in f:
                    if line.startswith("#"):
                        continue
                    p = line.strip().split(",")
                    if len(p) >= 4:
                        sent[(int(p[0]), int(p[1]), int(p[2]))] = (float(p[3]), float(p[4]) if len(p) > 4 else None)
    per_drone = {}
    hops = {"to_leader_sent": [], "leader_to_drone": []}
    for name in os.listdir(trace_dir):
        if name.startswith("drift_rx_") and name.endswith(".csv"):
            d = int(name[len("drift_rx_"):-4])
            xs = []
            with open(os.path.join(trace_dir, name)) as f:
                for line in f:
                    if line.startswith("#"):
                        continue
                    p = line.strip().split(",")
                    if len(p) < 4:
                        continue
                    key = (int(p[0]), int(p[1]), int(p[2]))
                    t_rx = float(p[3])
                    if key in sent and t_begin <= t_rx <= t_end:
                        xs.append(t_rx - sent[key][0])
                        if sent[key][1] is not None:
                            hops["leader_to_drone"].append(t_rx - sent[key][1])
            per_drone[d] = xs
    hops["to_leader_sent"] = [b - a for a, b in sent.values() if b is not None and t_begin <= b <= t_end]
    return sent, per_drone, hops


# ---- one point --------------------------------------------------------------


def run_point(args, n, disc, out_root, index):
    name = "n%03d_%s" % (n, disc)
    d = os.path.abspath(os.path.join(out_root, name))
    trace = os.path.join(d, "trace")
    if os.path.isdir(os.path.join(d, "launch")):
        shutil.rmtree(os.path.join(d, "launch"))  # no stale sim.log / pids.txt of an earlier run
    os.makedirs(trace, exist_ok=True)
    for f in os.listdir(trace):
        os.remove(os.path.join(trace, f))
    scen = os.path.join(d, "scenario.yaml")
    write_scenario(scen, n, trace, args.start_timeout)
    domain = args.domain_base + index
    exe = os.path.join(ROOT, args.build, "bin/swarmsight")
    cmd = [exe, "launch", scen, "--mode", args.mode, "--speed", str(args.speed), "--distance", str(args.distance),
           "--domain", str(domain), "--out", os.path.join(d, "launch"), "--progress", "10"]
    if args.dds_lease:
        cmd += ["--dds-lease", str(args.dds_lease)]
    if args.dds_announce:
        cmd += ["--dds-announce", str(args.dds_announce)]
    if args.drone_nice:
        cmd += ["--drone-nice", str(args.drone_nice)]
    if args.no_parameter_services:
        cmd += ["--no-parameter-services"]
    ds_ports = []
    if disc == "server":
        # Inside the run's own domain port block (DDS uses +0/+1 and +10+2p /
        # +11+2p for participant p < 115), which the domain lock below keeps
        # to this run: no other test's participants or servers are there.
        base = 7400 + 250 * domain
        ds_ports = [base + 240, base + 241]
        cmd += ["--discovery-servers", "127.0.0.1:%d,127.0.0.1:%d" % tuple(ds_ports)]
    res = {"n": n, "discovery": disc, "domain": domain, "speed": args.speed, "distance_m": args.distance,
           "start_timeout_s": args.start_timeout or 60.0,
           "mode": args.mode, "command": " ".join(cmd), "dir": d, "dds_lease_s": args.dds_lease or 2.0,
           "dds_announce_s": args.dds_announce or 0.5, "drone_nice": args.drone_nice, "parameter_services": not args.no_parameter_services}
    lockf = open(LOCK, "a")
    print("[scale] %s: waiting for the measurement lock" % name, file=sys.stderr, flush=True)
    fcntl.flock(lockf, fcntl.LOCK_EX)
    # The test suites take their DDS domains with the same lock files
    # (tests/support/test_domain.hpp): hold this run's domain too.
    domain_lock = open("/tmp/swarmsight-domain-%d.lock" % domain, "a")
    print("[scale] %s: waiting for domain %d" % (name, domain), file=sys.stderr, flush=True)
    fcntl.flock(domain_lock, fcntl.LOCK_EX)
    servers = []
    launch = None
    spdp = None
    try:
        res["loadavg_before"] = loadavg()
        res["nft"] = nft_setup(domain, ds_ports)
        res["server_backup"] = bool(ds_ports) and bool(args.server_backup)
        if args.spdp_trace:
            # Every participant announcement of the run's domain and servers
            # (scripts/spdp_trace.py): a diagnostic, off by default.
            spdp = subprocess.Popen([sys.executable, os.path.join(ROOT, "scripts/spdp_trace.py"), "capture",
                                     "--domain", str(domain), "--ports", ",".join(str(x) for x in ds_ports),
                                     "--out", os.path.join(d, "spdp.csv"), "--duration", str(args.timeout + 60)],
                                    stderr=open(os.path.join(d, "spdp.err"), "w"))
            res["spdp_trace"] = os.path.join(d, "spdp.csv")
            time.sleep(0.5)  # the capture socket exists before the first datagram (not a measurement)
        for k, port in enumerate(ds_ports):
            sd = os.path.join(d, "server_%d" % k)
            os.makedirs(sd, exist_ok=True)
            argv = ["/usr/bin/fast-discovery-server", "-i", str(k), "-l", "127.0.0.1", "-p", str(port)]
            if k == 1 and args.server_backup:
                argv.append("-b")
            servers.append(subprocess.Popen(argv, cwd=sd, stdout=open(os.path.join(sd, "server.log"), "w"),
                                            stderr=subprocess.STDOUT))
        if servers:
            time.sleep(0.5)  # the servers' sockets exist before the first client (not a measurement)
        net0 = lo_counters()
        nft0 = nft_read() if res["nft"] else None
        t_spawn = time.time()
        # TZ=UTC: the containers' log times ("[HH:MM:SS.mmm]", local time)
        # are read as UTC by log_time().
        launch = subprocess.Popen(cmd, stdout=open(os.path.join(d, "launch.out"), "w"),
                                  stderr=open(os.path.join(d, "launch.err"), "w"), cwd=ROOT,
                                  env=dict(os.environ, TZ="UTC"))
        sim_log = os.path.join(d, "launch", args.mode, "sim.log")
        pids_txt = os.path.join(d, "launch", "pids.txt")
        t_op = None
        pids = {}
        samples = {}
        win = None
        peak = {}
        deadline = t_spawn + args.timeout
        while launch.poll() is None and time.time() < deadline:
            time.sleep(0.2)
            if len(pids) < n + 1 + len(servers) and os.path.exists(pids_txt):
                got = {}
                with open(pids_txt) as f:
                    for line in f:
                        p = line.split()
                        if len(p) == 3 and p[0] == args.mode:
                            got[p[1]] = int(p[2])
                if len(got) >= n + 1:  # launch writes the file once every container is spawned
                    pids = got
                    for k, s in enumerate(servers):
                        pids["ds_%d" % k] = s.pid
            for pname, pid in pids.items():
                m = proc_mem(pid)
                if m:
                    pk = peak.setdefault(pname, {})
                    for k, v in m.items():
                        pk[k] = max(pk.get(k, 0), v)
            if t_op is None and os.path.exists(sim_log):
                with open(sim_log, errors="replace") as f:
                    for line in f:
                        m = re.search(r"swarm operational after ([\d.]+) s", line)
                        if m:
                            t = log_time(line, t_spawn)
                            t_op = t if t is not None else time.time()
                            res["sim_operational_after_s"] = float(m.group(1))
                            c = re.search(r"sim clock ([\d.]+) s", line)
                            # The clock starts once the simulator's every output is matched by
                            # a drone's reader, and runs at --speed in the pre-flight.
                            if c:
                                res["spawn_to_sim_clock_start_s"] = t_op - float(c.group(1)) / args.speed - t_spawn
                            res["spawn_to_operational_s"] = t_op - t_spawn
                            # CPU each process used from its start to the operational swarm [s]
                            # (the discovery servers' start-up work shows here, not in the window).
                            res["cpu_s_to_operational"] = {p: proc_cpu(pid) for p, pid in pids.items()}
                            res["discovery_phase"] = {"lo": diff(lo_counters(), net0),
                                                      "nft": diff_nft(nft_read(), nft0) if res["nft"] else None}
            now = time.time()
            if t_op is not None and win is None and now >= t_op + args.settle:
                win = {"t0": now, "lo0": lo_counters(), "nft0": nft_read() if res["nft"] else None,
                       "cpu0": {p: proc_cpu(pid) for p, pid in pids.items()}}
            if win is not None and "t1" not in win and now >= win["t0"] + args.window:
                win.update({"t1": now, "lo1": lo_counters(), "nft1": nft_read() if res["nft"] else None,
                            "cpu1": {p: proc_cpu(pid) for p, pid in pids.items()},
                            "mem1": {p: proc_mem(pid) for p, pid in pids.items()}})
        if launch.poll() is None:
            res["timeout"] = True
            launch.send_signal(signal.SIGINT)
            try:
                launch.wait(30)
            except subprocess.TimeoutExpired:
                launch.kill()
                launch.wait()
        res["launch_exit"] = launch.returncode
        res["wall_s"] = time.time() - t_spawn
        res["loadavg_after"] = loadavg()
    finally:
        if spdp is not None and spdp.poll() is None:
            spdp.send_signal(signal.SIGINT)
            try:
                spdp.wait(10)
            except subprocess.TimeoutExpired:
                spdp.kill()
        for s in servers:
            if s.poll() is None:
                s.terminate()
                try:
                    s.wait(5)
                except subprocess.TimeoutExpired:
                    s.kill()
        if launch is not None and launch.poll() is None:
            launch.kill()
        if res.get("nft"):
            nft_teardown()
        domain_lock.close()  # drops its lock
        fcntl.flock(lockf, fcntl.LOCK_UN)
        lockf.close()

    # ---- results of the point
    res["pids"] = pids
    if win is None or "t1" not in win:
        res["window"] = None
        res["error"] = res.get("error", "") + ("no steady window (operational: %s; flight too short for settle + "
                                               "window?)" % ("yes" if t_op else "no"))
    else:
        dt = win["t1"] - win["t0"]
        lo = diff(win["lo1"], win["lo0"])
        res["window"] = {"t0": win["t0"], "t1": win["t1"], "s": dt,
                         "lo_packets_per_s": lo["rx_packets"] / dt, "lo_bytes_per_s": lo["rx_bytes"] / dt}
        if res["nft"]:
            nf = diff_nft(win["nft1"], win["nft0"])
            res["window"]["nft_bytes_per_s"] = {k: v["bytes"] / dt for k, v in nf.items()}
            res["window"]["nft_packets_per_s"] = {k: v["packets"] / dt for k, v in nf.items()}
            res["window"]["swarm_bytes_per_s"] = sum(v["bytes"] for v in nf.values()) / dt
            res["window"]["swarm_packets_per_s"] = sum(v["packets"] for v in nf.values()) / dt
        cpu = {}
        for p in pids:
            a, b = win["cpu0"].get(p), win["cpu1"].get(p)
            cpu[p] = None if a is None or b is None else (b - a) / dt
        res["cpu_s_per_s"] = cpu
        res["mem_kib_end"] = win["mem1"]
    res["mem_kib_peak"] = peak
    drones = {}
    for i in range(n):
        drones[i] = parse_drone_log(os.path.join(d, "launch", args.mode, "drone_%d.log" % i), t_spawn, t_op)
    res["drones"] = drones
    loaded = [v.get("loaded_s") for v in drones.values()]
    res["spawn_to_all_loaded_s"] = max(loaded) if loaded and None not in loaded else None
    lead = [v["leader_line_s"] for v in drones.values()]
    res["spawn_to_all_following_s"] = max(lead) if lead and None not in lead else None
    leaders = set(v["leader"] if v["leader"] != "self" else i for i, v in drones.items())
    res["leaders_at_operational"] = sorted(str(x) for x in leaders)
    res["drones_that_led_at_start"] = sorted(i for i, v in drones.items()
                                             if any("became leader" in c for c in v["leader_changes"]))
    disc_t = [v["discovery_complete_s"] for v in drones.values()]
    res["discovery_complete_all"] = None not in disc_t
    res["discovery_complete_max_s"] = max(disc_t) if None not in disc_t else None
    res["discovery_incomplete"] = [i for i, v in drones.items() if v["discovery_complete_s"] is None]
    if res.get("window"):
        sent, per, hops = latencies(trace, res["window"]["t0"], res["window"]["t1"])
        allx = [x for xs in per.values() for x in xs]
        res["latency"] = {"drift_messages_after_fusion": len(sent), "pairs": len(allx),
                          "detection_to_drift_sent_p50_ms": ms(percentile(hops["to_leader_sent"], 50)),
                          "detection_to_drift_sent_p99_ms": ms(percentile(hops["to_leader_sent"], 99)),
                          "drift_sent_to_received_p50_ms": ms(percentile(hops["leader_to_drone"], 50)),
                          "drift_sent_to_received_p99_ms": ms(percentile(hops["leader_to_drone"], 99)),
                          "p50_ms": ms(percentile(allx, 50)), "p90_ms": ms(percentile(allx, 90)),
                          "p99_ms": ms(percentile(allx, 99)), "max_ms": ms(max(allx) if allx else None),
                          "per_drone_p50_ms": {k: ms(percentile(v, 50)) for k, v in sorted(per.items())},
                          "per_drone_p99_ms": {k: ms(percentile(v, 99)) for k, v in sorted(per.items())},
                          "drones_with_samples": sum(1 for v in per.values() if v)}
    res["report"] = read_report(d, args.mode)
    res["achieved_speed"] = achieved_speed(d, args.mode, t_spawn)
    return res


def achieved_speed(d, mode, t_spawn):
    """Sim seconds per wall second over the flight, from the simulator's progress lines."""
    pts = []
    try:
        with open(os.path.join(d, "launch", mode, "sim.log"), errors="replace") as f:
            for line in f:
                m = re.search(r"progress: \[\w+\] t = +([\d.]+) s", line)
                t = log_time(line, t_spawn) if m else None
                if t is not None:
                    pts.append((t, float(m.group(1))))
    except OSError:
        return None
    if len(pts) < 2 or pts[-1][0] <= pts[0][0]:
        return None
    return (pts[-1][1] - pts[0][1]) / (pts[-1][0] - pts[0][0])


def read_report(d, mode):
    """The flight's own figures from launch's report.json (the run was a real flight)."""
    try:
        with open(os.path.join(d, "launch", "report.json")) as f:
            rep = json.load(f)
        m = rep["modes"][mode]
        return {"failures": rep.get("failures"),
                "rpe_paper_final": m.get("rpe_paper_final"), "rpe_paper_mean": m.get("rpe_paper_mean"),
                "rpe_pair_mean_final": m.get("rpe_pair_mean_final"),
                "detections_used": m.get("detections_used"), "collisions": m.get("collisions"),
                "metrics_duration_s": m.get("metrics_duration_s")}
    except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
        return {"error": str(e)}


def ms(x):
    return None if x is None else 1000.0 * x


def diff(a, b):
    return {k: a[k] - b[k] for k in a} if a and b else None


def diff_nft(a, b):
    if not a or not b:
        return None
    return {k: {"packets": a[k]["packets"] - b[k]["packets"], "bytes": a[k]["bytes"] - b[k]["bytes"]} for k in a
            if k in b}


def cmd_run(args):
    ns = [int(x) for x in args.n.split(",")]
    modes = args.discovery.split(",")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "results.json")
    results = []
    if os.path.exists(path) and args.append:
        with open(path) as f:
            results = json.load(f)["points"]
    index = len(results)
    for n in ns:
        for disc in modes:
            print("[scale] N = %d, discovery %s" % (n, disc), file=sys.stderr, flush=True)
            r = run_point(args, n, disc, args.out, index % 40)
            index += 1
            results = [x for x in results if not (x["n"] == n and x["discovery"] == disc)] + [r]
            summary(r)
            with open(path, "w") as f:
                json.dump({"machine": machine(), "points": results}, f, indent=1, default=str)
    print("results in %s" % path)


def machine():
    info = {"nproc": os.cpu_count()}
    try:
        with open("/etc/debian_version") as f:
            info["debian"] = f.read().strip()
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
        info["git"] = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                                     text=True).stdout.strip()
    except OSError:
        pass
    return info


def drone_stats(r):
    """(mean, max, leader) CPU s/s and (mean, max) RssAnon MiB over the drone containers."""
    cpu = r.get("cpu_s_per_s") or {}
    mem = r.get("mem_kib_end") or {}
    lead = None
    for i, v in r["drones"].items():
        if v["leader"] == "self":
            lead = "drone_%s" % i
    dc = [v for k, v in cpu.items() if k.startswith("drone_") and v is not None and k != lead]
    ra = [v["RssAnon"] / 1024.0 for k, v in mem.items() if k.startswith("drone_") and v]
    rv = [v["VmRSS"] / 1024.0 for k, v in mem.items() if k.startswith("drone_") and v]
    return {"follower_cpu_mean": sum(dc) / len(dc) if dc else None, "follower_cpu_max": max(dc) if dc else None,
            "leader": lead, "leader_cpu": cpu.get(lead), "sim_cpu": cpu.get("sim"),
            "ds_cpu": sum(v for k, v in cpu.items() if k.startswith("ds_") and v is not None) if any(
                k.startswith("ds_") for k in cpu) else None,
            "total_cpu": sum(v for v in cpu.values() if v is not None) if cpu else None,
            "anon_mean": sum(ra) / len(ra) if ra else None, "anon_max": max(ra) if ra else None,
            "leader_anon": (mem.get(lead) or {}).get("RssAnon", 0) / 1024.0 if lead and mem.get(lead) else None,
            "rss_mean": sum(rv) / len(rv) if rv else None}


def summary(r):
    s = drone_stats(r)
    w = r.get("window") or {}
    lat = r.get("latency") or {}
    print("[scale] N=%d %s: exit %s, load %s -> %s, all following %.2f s, operational %.2f s, discovery complete %s "
          "(max %s s), swarm %.0f pkt/s %.1f kB/s, CPU total %s, follower %s, leader %s, latency p50 %s p99 %s ms (%s)" % (
              r["n"], r["discovery"], r.get("launch_exit"), r.get("loadavg_before"), r.get("loadavg_after"),
              r.get("spawn_to_all_following_s") or -1, r.get("spawn_to_operational_s") or -1,
              r.get("discovery_complete_all"), r.get("discovery_complete_max_s"), w.get("swarm_packets_per_s", -1),
              w.get("swarm_bytes_per_s", -1) / 1000.0, fmt(s["total_cpu"]), fmt(s["follower_cpu_mean"]),
              fmt(s["leader_cpu"]), fmt(lat.get("p50_ms")), fmt(lat.get("p99_ms")), r.get("error", "")),
          file=sys.stderr, flush=True)


def fmt(x, f="%.3f"):
    return "—" if x is None else f % x


# ---- fits and report --------------------------------------------------------


def fit_power(ns, ys):
    """Least squares of log y = log a + k log n: (a, k, r2)."""
    pts = [(math.log(n), math.log(y)) for n, y in zip(ns, ys) if y is not None and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in pts)
    k = sxy / sxx
    a = math.exp(my - k * mx)
    ss_res = sum((p[1] - (math.log(a) + k * p[0])) ** 2 for p in pts)
    ss_tot = sum((p[1] - my) ** 2 for p in pts)
    return {"a": a, "k": k, "r2": 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0, "points": len(pts)}


def fit_quadratic(ns, ys):
    """Least squares of y = a + b n + c n^2 (normal equations, 3x3)."""
    pts = [(float(n), y) for n, y in zip(ns, ys) if y is not None]
    if len(pts) < 3:
        return None
    s = [sum(n ** k for n, _ in pts) for k in range(5)]
    t = [sum(y * n ** k for n, y in pts) for k in range(3)]
    m = [[s[0], s[1], s[2], t[0]], [s[1], s[2], s[3], t[1]], [s[2], s[3], s[4], t[2]]]
    for i in range(3):
        piv = max(range(i, 3), key=lambda r: abs(m[r][i]))
        m[i], m[piv] = m[piv], m[i]
        for r in range(3):
            if r != i:
                f = m[r][i] / m[i][i]
                m[r] = [x - f * y for x, y in zip(m[r], m[i])]
    return {"a": m[0][3] / m[0][0], "b": m[1][3] / m[1][1], "c": m[2][3] / m[2][2], "points": len(pts)}


FIGURES = [
    # key, title, unit, getter
    ("swarm_bytes", "bytes/s of the run on lo (its domain's ports + servers)", "kB/s",
     lambda r, s: (r.get("window") or {}).get("swarm_bytes_per_s", 0) / 1000.0 or None),
    ("swarm_packets", "datagrams/s of the run on lo", "packets/s",
     lambda r, s: (r.get("window") or {}).get("swarm_packets_per_s")),
    ("disc_bytes", "discovery bytes/s (metatraffic + server ports)", "kB/s",
     lambda r, s: ((lambda b: (b.get("meta", 0) + b.get("ds", 0)) / 1000.0)((r.get("window") or {}).get("nft_bytes_per_s") or {})) or None),
    ("user_per_sim_s", "user-data bytes per simulated second", "kB per sim s",
     lambda r, s: (((r.get("window") or {}).get("nft_bytes_per_s") or {}).get("user", 0) / 1000.0 / r["achieved_speed"])
     if r.get("achieved_speed") else None),
    ("cpu_per_sim_s", "CPU of all processes per simulated second", "CPU s per sim s",
     lambda r, s: s["total_cpu"] / r["achieved_speed"] if r.get("achieved_speed") and s["total_cpu"] else None),
    ("follower_cpu", "CPU per follower container (mean) per simulated second", "CPU s per sim s",
     lambda r, s: s["follower_cpu_mean"] / r["achieved_speed"] if r.get("achieved_speed") and s["follower_cpu_mean"] else None),
    ("leader_cpu", "CPU of the leader container per simulated second", "CPU s per sim s",
     lambda r, s: s["leader_cpu"] / r["achieved_speed"] if r.get("achieved_speed") and s["leader_cpu"] else None),
    ("anon", "RssAnon per drone container (mean)", "MiB", lambda r, s: s["anon_mean"]),
    ("following", "spawn -> every drone follows one leader", "s", lambda r, s: r.get("spawn_to_all_following_s")),
    ("operational", "spawn -> swarm operational (start gate)", "s", lambda r, s: r.get("spawn_to_operational_s")),
    ("lat_p50", "detection -> drift at every drone, p50", "ms", lambda r, s: (r.get("latency") or {}).get("p50_ms")),
    ("lat_p99", "detection -> drift at every drone, p99", "ms", lambda r, s: (r.get("latency") or {}).get("p99_ms")),
]


def svg_plot(path, title, unit, series):
    """Log-log plot of series {label: [(n, y)]} with the fitted power laws."""
    W, H, L, R, T, B = 520, 340, 70, 150, 30, 45
    pts = [p for s in series.values() for p in s["pts"] if p[1] and p[1] > 0]
    if not pts:
        return False
    xmin, xmax = min(p[0] for p in pts) / 1.2, max(p[0] for p in pts) * 1.2
    ymin, ymax = min(p[1] for p in pts) / 1.5, max(p[1] for p in pts) * 1.5
    lx = lambda x: L + (math.log(x) - math.log(xmin)) / (math.log(xmax) - math.log(xmin)) * (W - L - R)
    ly = lambda y: H - B - (math.log(y) - math.log(ymin)) / (math.log(ymax) - math.log(ymin)) * (H - T - B)
    o = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="11">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%d" y="18" font-size="13">%s</text>' % (L, title),
         '<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="black"/>' % (L, T, W - L - R, H - T - B)]
    for n in (4, 8, 16, 32, 64, 100):
        if xmin <= n <= xmax:
            o.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#ddd"/>' % (lx(n), T, lx(n), H - B))
            o.append('<text x="%.1f" y="%d" text-anchor="middle">%d</text>' % (lx(n), H - B + 14, n))
    e = math.floor(math.log10(ymin))
    while 10 ** e <= ymax:
        for m in (1, 2, 5):
            y = m * 10 ** e
            if ymin <= y <= ymax:
                o.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#eee"/>' % (L, ly(y), W - R, ly(y)))
                o.append('<text x="%d" y="%.1f" text-anchor="end">%g</text>' % (L - 4, ly(y) + 4, y))
        e += 1
    o.append('<text x="%d" y="%d" text-anchor="middle">N (drone containers)</text>' % ((L + W - R) // 2, H - 8))
    o.append('<text x="14" y="%d" transform="rotate(-90 14 %d)" text-anchor="middle">%s</text>' % (
        (T + H - B) // 2, (T + H - B) // 2, unit))
    colors = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]
    for k, (label, s) in enumerate(series.items()):
        c = colors[k % len(colors)]
        ps = sorted(p for p in s["pts"] if p[1] and p[1] > 0)
        o.append('<polyline fill="none" stroke="%s" stroke-width="1.5" points="%s"/>' % (
            c, " ".join("%.1f,%.1f" % (lx(x), ly(y)) for x, y in ps)))
        for x, y in ps:
            o.append('<circle cx="%.1f" cy="%.1f" r="3" fill="%s"/>' % (lx(x), ly(y), c))
        f = s.get("fit")
        if f:
            xs = [xmin * 1.2 * (xmax / xmin / 1.44) ** (i / 20.0) for i in range(21)]
            o.append('<polyline fill="none" stroke="%s" stroke-dasharray="4,3" points="%s"/>' % (
                c, " ".join("%.1f,%.1f" % (lx(x), ly(f["a"] * x ** f["k"])) for x in xs
                            if ymin <= f["a"] * x ** f["k"] <= ymax)))
        o.append('<text x="%d" y="%d" fill="%s">%s</text>' % (W - R + 8, T + 14 + 30 * k, c, label))
        if f:
            o.append('<text x="%d" y="%d" fill="%s">∝ n^%.2f (R²=%.2f)</text>' % (W - R + 8, T + 28 + 30 * k, c, f["k"],
                                                                             f["r2"]))
    o.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(o) + "\n")
    return True


def mode_of(r):
    """simple | server (two plain servers) | server -b (the second a BACKUP server).

    Points measured before --server-backup existed had no key and ran with -b."""
    lease = "" if r.get("dds_lease_s", 2.0) == 2.0 else ", lease %g s" % r["dds_lease_s"]
    if r["discovery"] != "server":
        return r["discovery"] + lease
    return ("server -b" if r.get("server_backup", True) else "server") + lease


def cmd_report(args):
    points = []
    for path in args.results:
        with open(path) as f:
            points += json.load(f)["points"]
    pts = sorted(points, key=lambda r: (mode_of(r), r["n"], r.get("start_timeout_s", 60.0)))
    for r in pts:
        # The run's folder (logs) may be gone (results.json copied to
        # docs/figures): then the figures stored in the point are used.
        if os.path.isdir(r["dir"]):
            r["report"] = read_report(r["dir"], r["mode"])
            t0 = (r.get("window") or {}).get("t0") or time.time()
            r["achieved_speed"] = achieved_speed(r["dir"], r["mode"], t0 - 100)
    fits = {}
    os.makedirs(args.figures, exist_ok=True)
    for key, title, unit, get in FIGURES:
        series = {}
        for disc in ("simple", "server"):
            # One point per N: a flight that had a steady window (a failed start has none)
            # in which every drone received drift estimates (the swarm worked).
            rs = {}
            for r in pts:
                if (mode_of(r) == disc and r.get("window")
                        and (r.get("latency") or {}).get("drones_with_samples", 0) == r["n"]):
                    rs[r["n"]] = r
            xy = [(r["n"], get(r, drone_stats(r))) for r in rs.values()]
            xy = [(n, y) for n, y in xy if y is not None]
            if not xy:
                continue
            fp = fit_power([n for n, _ in xy], [y for _, y in xy]) if len(xy) >= 4 else None
            fq = fit_quadratic([n for n, _ in xy], [y for _, y in xy]) if len(xy) >= 4 else None
            label = "simple discovery" if disc == "simple" else "discovery server"
            series[label] = {"pts": xy, "fit": fp}
            fits["%s/%s" % (key, disc)] = {"power": fp, "quadratic": fq, "points": xy, "unit": unit, "title": title}
        if args.figures and series and key in args.plots.split(","):
            svg_plot(os.path.join(args.figures, "scale_%s.svg" % key), title, unit, series)
    with open(os.path.join(os.path.dirname(args.results[0]), "fits.json"), "w") as f:
        json.dump(fits, f, indent=1)
    lines = []

    def table(header, rows):
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + " --- |" * len(header))
        for row in rows:
            lines.append("| " + " | ".join(str(x) for x in row) + " |")
        lines.append("")

    rows_a, rows_b = [], []
    for r in pts:
        s = drone_stats(r)
        w = r.get("window") or {}
        nb = w.get("nft_bytes_per_s") or {}
        lat = r.get("latency") or {}
        rep = r.get("report") or {}
        dr = r.get("drones", {}).values()
        complete = sum(1 for v in dr if v.get("discovery_complete_s") is not None)
        nosum = sum(1 for v in dr if v.get("discovery") is None)
        disc_text = "%d of %d%s" % (complete, r["n"], " (%d no summary)" % nosum if nosum else "")
        sp = r.get("achieved_speed")
        rows_a.append([r["n"], mode_of(r), "%g" % r.get("start_timeout_s", 60.0), r.get("launch_exit"),
                       "%s → %s" % (r["loadavg_before"][0], r["loadavg_after"][0]),
                       fmt(r.get("spawn_to_all_loaded_s"), "%.1f"), fmt(r.get("spawn_to_sim_clock_start_s"), "%.1f"),
                       fmt(r.get("spawn_to_all_following_s"), "%.1f"), fmt(r.get("spawn_to_operational_s"), "%.1f"),
                       len(r.get("drones_that_led_at_start") or []), disc_text])
        if not w:
            continue
        user = nb.get("user", 0) / 1000.0 if nb else None
        rows_b.append([r["n"], mode_of(r), fmt(sp, "%.2f×"), fmt(w.get("swarm_packets_per_s"), "%.0f"),
                       fmt((w.get("swarm_bytes_per_s") or 0) / 1000.0, "%.0f"),
                       fmt((nb.get("meta", 0) + nb.get("ds", 0)) / 1000.0 if nb else None, "%.1f"),
                       "%s (%s)" % (fmt(user, "%.0f"), fmt(user / sp if user is not None and sp else None, "%.0f")),
                       "%s (%s)" % (fmt(s["total_cpu"], "%.2f"),
                                    fmt(s["total_cpu"] / sp if s["total_cpu"] and sp else None, "%.2f")),
                       "%s / %s" % (fmt(s["follower_cpu_mean"], "%.3f"), fmt(s["follower_cpu_max"], "%.3f")),
                       fmt(s["leader_cpu"], "%.3f"), fmt(s["sim_cpu"], "%.3f"), fmt(s["ds_cpu"], "%.3f"),
                       "%s / %s" % (fmt(s["anon_mean"], "%.1f"), fmt(s["rss_mean"], "%.1f")),
                       "%s / %s" % (fmt(lat.get("p50_ms"), "%.2f"), fmt(lat.get("p99_ms"), "%.1f")),
                       "%s / %s" % (fmt(lat.get("detection_to_drift_sent_p50_ms"), "%.2f"),
                                    fmt(lat.get("detection_to_drift_sent_p99_ms"), "%.1f")),
                       "%s / %s" % (fmt(lat.get("drift_sent_to_received_p50_ms"), "%.2f"),
                                    fmt(lat.get("drift_sent_to_received_p99_ms"), "%.1f")),
                       lat.get("pairs", "—"), rep.get("detections_used", "—"), fmt(rep.get("rpe_pair_mean_final"), "%.2f")])
    table(["N", "discovery", "start budget [s]", "launch exit", "load before → after", "spawn → all loaded [s]",
           "→ sim clock starts (every reader matched) [s]", "→ all follow one leader [s]", "→ operational [s]",
           "drones that became leader at start", "containers whose summary says discovery complete"], rows_a)
    table(["N", "discovery", "sim speed reached", "datagrams/s", "kB/s", "of which discovery kB/s",
           "user data kB/s (per sim s)", "CPU all processes s/s (per sim s)", "CPU follower mean / max", "CPU leader",
           "CPU sim", "CPU servers", "RssAnon / VmRSS per drone [MiB]", "detection → drift at every drone p50 / p99 [ms]",
           "of which detection → drift sent", "drift sent → received", "pairs", "detections used",
           "final RPE per pair [m]"], rows_b)
    lines.append("")
    lines.append("| figure | discovery | points | a·n^k: k (R²) | a + b·n + c·n² |")
    lines.append("| --- | --- | --- | --- | --- |")
    for key, f in fits.items():
        p, q = f["power"], f["quadratic"]
        if len(f["points"]) < 4:
            continue  # no law from fewer than 4 points (fits.json still lists them)
        lines.append("| %s [%s] | %s | %d | %s | %s |" % (
            f["title"], f["unit"], key.split("/")[1], len(f["points"]),
            "a = %.4g, k = %.2f (%.3f)" % (p["a"], p["k"], p["r2"]) if p else "—",
            "%.4g + %.4g·n + %.4g·n²" % (q["a"], q["b"], q["c"]) if q else "—"))
    text = "\n".join(lines) + "\n"
    if args.md:
        with open(args.md, "w") as f:
            f.write(text)
    print(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--n", default="4,8,16,32")
    r.add_argument("--discovery", default="simple,server")
    r.add_argument("--mode", default="active")
    r.add_argument("--speed", type=float, default=1.0)
    r.add_argument("--distance", type=float, default=40.0, help="flight.distance override [m]")
    r.add_argument("--settle", type=float, default=5.0, help="wall s after operational before the window")
    r.add_argument("--window", type=float, default=20.0, help="steady window [wall s]")
    r.add_argument("--timeout", type=float, default=900.0)
    r.add_argument("--start-timeout", type=float, default=0.0,
                   help="world_sim start_timeout_s [wall s] (0 = the default 60 s)")
    r.add_argument("--domain-base", type=int, default=120)
    r.add_argument("--build", default="build")
    r.add_argument("--out", default="out/scale")
    r.add_argument("--server-backup", type=int, default=0,
                   help="1: the second discovery server is a BACKUP server (-b, persists its database); 0: a plain SERVER")
    r.add_argument("--dds-lease", type=float, default=0.0,
                   help="launch --dds-lease: every container's participant lease [s] (0 = the default, 2 s)")
    r.add_argument("--dds-announce", type=float, default=0.0,
                   help="launch --dds-announce: every container's announcement period [s] (0 = the default, 0.5 s)")
    r.add_argument("--drone-nice", type=int, default=0,
                   help="launch --drone-nice: the drone containers run this much nicer than the simulator and the "
                        "discovery servers (0 = all at nice 0)")
    r.add_argument("--no-parameter-services", action="store_true",
                   help="launch --no-parameter-services: ~108 fewer endpoints per drone container")
    r.add_argument("--spdp-trace", action="store_true",
                   help="capture every participant announcement into <point>/spdp.csv (scripts/spdp_trace.py)")
    r.add_argument("--append", action="store_true", help="keep the other points of an earlier results.json")
    r.set_defaults(func=cmd_run)
    p = sub.add_parser("report")
    p.add_argument("results", nargs="+", help="results.json of one or more runs")
    p.add_argument("--figures", default="docs/figures")
    p.add_argument("--plots", default="swarm_bytes,disc_bytes,user_per_sim_s,cpu_per_sim_s,operational,lat_p99")
    p.add_argument("--md", default="")
    p.set_defaults(func=cmd_report)
    args = ap.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
