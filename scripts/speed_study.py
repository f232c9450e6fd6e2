#!/usr/bin/python3
"""The launcher at speed (issue 18, item 6).

Flies line4 with `swarmsight launch` (the simulator container + one real drone
container per drone over Fast DDS on loopback) at several `--speed`s and
seeds, one launch per hold of the measurement lock (/tmp/swarmsight-measure.lock,
fcntl.flock as `flock` does, so other measurements interleave), recording
/proc/loadavg before and after each run, and judges each speed against the
`--speed 1` runs of the same seed (docs/benchmarks.md, "The launcher at speed").

  /usr/bin/python3 scripts/speed_study.py run --speeds 16,8,4,2,1 --seeds 1,2,3 --reps 2 --out out/speed
  /usr/bin/python3 scripts/speed_study.py report out/speed --svg docs/figures/launch_speed_rpe.svg

Each run appends one JSON line to OUT/runs.jsonl (the launch's own figures from
its report.json and sim.log). Python standard library only; the plot is SVG
written by hand.
"""
import argparse
import fcntl
import json
import math
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scale_study import log_time  # noqa: E402  (one parser of the containers' "[HH:MM:SS.mmm]" lines)

LOCK = "/tmp/swarmsight-measure.lock"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PROGRESS_T = re.compile(r"progress: \[\w+\] t = +([\d.]+) s")
OPERATIONAL = re.compile(r"progress: \[\w+\] swarm operational after ([\d.]+) s")

# The --speed 1 launch runs of docs/experiments.md ("Issue 14 in `launch`"),
# four per seed: (final, flight-mean) paper-RPE [m], main 427bc53 / f50de96.
DOC_1X = {
    1: [(4.118, 3.999), (4.659, 3.536), (3.918, 3.606), (3.841, 3.579)],
    2: [(2.508, 2.192), (1.763, 2.128), (1.023, 2.082), (1.537, 2.184)],
    3: [(1.609, 3.392), (2.194, 3.492), (4.360, 3.640), (2.062, 3.744)],
}


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def sim_log_figures(path, day0):
    """Reached speed (sim s per wall s between the first and the last progress
    line of the flight) and the sim's start-up (spawn -> swarm operational)."""
    pts, operational = [], None
    try:
        with open(path, errors="replace") as f:
            for line in f:
                m = PROGRESS_T.search(line)
                if m:
                    t = log_time(line, day0)
                    if t is not None:
                        pts.append((t, float(m.group(1))))
                m = OPERATIONAL.search(line)
                if m:
                    operational = float(m.group(1))
    except OSError:
        return None, None
    reached = None
    if len(pts) >= 2 and pts[-1][0] > pts[0][0]:
        reached = (pts[-1][1] - pts[0][1]) / (pts[-1][0] - pts[0][0])
    return reached, operational


def run_one(args, speed, seed, rep):
    out = os.path.join(args.out, "%s_s%d_x%g_r%d" % (args.mode, seed, speed, rep))
    cmd = [os.path.join(ROOT, "build/bin/swarmsight"), "launch", os.path.join(ROOT, "config/scenarios/line4.yaml"),
           "--mode", args.mode, "--seed", str(seed), "--speed", "%g" % speed, "--out", out]
    with open(LOCK, "a") as lock:
        t_wait = time.time()
        fcntl.flock(lock, fcntl.LOCK_EX)  # one launch per hold
        try:
            waited = time.time() - t_wait
            before = loadavg()
            t0 = time.time()
            with open(out + ".log", "w") as log:
                rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
            wall = time.time() - t0
            after = loadavg()
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    r = {"mode": args.mode, "seed": seed, "speed": speed, "rep": rep, "rc": rc, "wall_s": wall,
         "lock_wait_s": waited, "load_before": before, "load_after": after, "out": out,
         "git": subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                               text=True).stdout.strip(),
         "utc": time.strftime("%H:%M:%S", time.gmtime(t0))}
    try:
        with open(os.path.join(out, "report.json")) as f:
            rep_j = json.load(f)
        m = rep_j["modes"][args.mode]
        ws = m.get("world_sim", {})
        r.update({"final": m.get("rpe_paper_final"), "mean": m.get("rpe_paper_mean"),
                  "detections_used": m.get("detections_used"), "tasks": m.get("tasks"),
                  "collisions": m.get("collisions"), "fusion_drops": m.get("fusion_drops"),
                  "association": m.get("association"), "sim_time_s": ws.get("sim_time_s"),
                  "dropped_inputs": ws.get("dropped_inputs"), "preflight_wall_s": ws.get("preflight_wall_s"),
                  "mode_wall_s": rep_j.get("launch", {}).get("wall_time_s", {}).get(args.mode),
                  "failures": rep_j.get("failures")})
    except (OSError, ValueError, KeyError, TypeError) as e:
        r["error"] = str(e)
    r["reached_speed"], r["startup_s"] = sim_log_figures(os.path.join(out, args.mode, "sim.log"), t0)
    return r


def cmd_run(args):
    os.makedirs(args.out, exist_ok=True)
    speeds = [float(x) for x in args.speeds.split(",")]
    seeds = [int(x) for x in args.seeds.split(",")]
    deadline = time.time() + args.max_minutes * 60 if args.max_minutes else None
    for rep in range(args.first_rep, args.first_rep + args.reps):
        for seed in seeds:
            for speed in speeds:
                if deadline and time.time() > deadline:
                    print("[speed] out of time", file=sys.stderr)
                    return
                r = run_one(args, speed, seed, rep)
                with open(os.path.join(args.out, "runs.jsonl"), "a") as f:
                    f.write(json.dumps(r) + "\n")
                print("[speed] %s seed %d x%g rep %d: rc %d final %s mean %s det %s reached %s wall %.0f s load %s -> %s"
                      % (args.mode, seed, speed, rep, r["rc"], r.get("final"), r.get("mean"),
                         r.get("detections_used"), r.get("reached_speed"), r["wall_s"], r["load_before"],
                         r["load_after"]), file=sys.stderr, flush=True)


def mean_std(xs):
    m = sum(xs) / len(xs)
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / len(xs))


def read_runs(out, mode=None):
    runs = []
    with open(os.path.join(out, "runs.jsonl")) as f:
        for line in f:
            if line.strip():
                r = json.loads(line)
                if mode is None or r["mode"] == mode:
                    runs.append(r)
    return runs


def references(runs):
    """Per seed, the --speed 1 runs: the documented four plus this study's."""
    ref = {}
    for seed, pairs in DOC_1X.items():
        ref[seed] = list(pairs)
    for r in runs:
        if r["speed"] == 1 and r.get("final") is not None:
            ref.setdefault(r["seed"], []).append((r["final"], r["mean"]))
    return ref


def judge(xs, ref_xs):
    """|mean(xs) - mean(ref)| <= 2 sigma_ref sqrt(1/n + 1/m): the difference of the
    means within two of its standard errors, with the 1x runs' spread as the
    spread of one run. Returns (mean, delta, bound, ok)."""
    m, _ = mean_std(xs)
    mu, sigma = mean_std(ref_xs)
    bound = 2.0 * sigma * math.sqrt(1.0 / len(xs) + 1.0 / len(ref_xs))
    return m, m - mu, bound, abs(m - mu) <= bound


def tasks_ok(r):
    """No task rejected or aborted (one still running when the flight ended is not a fault)."""
    t = r.get("tasks") or {}
    return not t.get("aborted") and not t.get("rejected_safety") and not t.get("rejected_visibility")


def failed_in_flight(r):
    """A process that died or timed out before the simulator's result; an abort
    at shutdown (after the result, "(at stop)") leaves the flight's numbers whole."""
    return any("(at stop)" not in str(f.get("end", "")) for f in (r.get("failures") or []))


def drops_text(r):
    d = r.get("fusion_drops") or {}
    return ", ".join("%s %d" % (k, v) for k, v in sorted(d.items()) if v) or "none"


def cmd_report(args):
    runs = read_runs(args.out, "active")
    ref = references(runs)
    speeds = sorted({r["speed"] for r in runs})
    seeds = sorted({r["seed"] for r in runs})
    print("| speed | seed | run | UTC | load before → after | final / flight-mean RPE [m] | detections used | tasks done of sent |"
          " collisions | reached speed | start-up [s] | leader's fusion drops | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for sp in speeds:
        for seed in seeds:
            for r in sorted((r for r in runs if r["speed"] == sp and r["seed"] == seed), key=lambda r: r["rep"]):
                t = r.get("tasks") or {}
                print("| %g | %d | %d | %s | %s → %s | %s / %s | %s | %s of %s | %s | %s | %s | %s | %.0f |" % (
                    sp, seed, r["rep"], r["utc"], r["load_before"].split()[0], r["load_after"].split()[0],
                    fmt(r.get("final")), fmt(r.get("mean")), r.get("detections_used"), t.get("completed"),
                    t.get("sent"), r.get("collisions"), fmt(r.get("reached_speed"), "%.2f"),
                    fmt(r.get("startup_s"), "%.1f"), drops_text(r), r["wall_s"]))
    print()
    print("| speed | seed | runs | final: mean (Δ vs 1×, bound) | flight-mean: mean (Δ vs 1×, bound) | tasks, collisions,"
          " failures | reached ≥ 0.9×speed | passes |")
    print("|---|---|---|---|---|---|---|---|")
    verdict, accurate = {}, {}
    for sp in speeds:
        for seed in seeds:
            rs = [r for r in runs if r["speed"] == sp and r["seed"] == seed and r.get("final") is not None]
            if not rs:
                continue
            rf = [x[0] for x in ref[seed]]
            rm = [x[1] for x in ref[seed]]
            mf, df, bf, okf = judge([r["final"] for r in rs], rf)
            mm, dm, bm, okm = judge([r["mean"] for r in rs], rm)
            clean = all(tasks_ok(r) and not r.get("collisions") and not failed_in_flight(r) for r in rs)
            held = sp == 1 or all((r.get("reached_speed") or 0) >= 0.9 * sp for r in rs)
            ok = okf and okm and clean and held
            if sp != 1:  # 1x is the reference (its runs are in it)
                verdict.setdefault(sp, []).append(ok)
                accurate.setdefault(sp, []).append(okf and okm and clean)
            print("| %g | %d | %d | %.3f (%+.3f, ±%.3f) %s | %.3f (%+.3f, ±%.3f) %s | %s | %s | %s |" % (
                sp, seed, len(rs), mf, df, bf, "ok" if okf else "**out**", mm, dm, bm, "ok" if okm else "**out**",
                "clean" if clean else "**not clean**", "yes" if held else "**no**",
                "reference" if sp == 1 else ("yes" if ok else "**no**")))
    print()
    for seed in seeds:
        mf, sf = mean_std([x[0] for x in ref[seed]])
        mm, sm = mean_std([x[1] for x in ref[seed]])
        print("1× reference seed %d: %d runs, final %.3f ± %.3f, flight-mean %.3f ± %.3f" % (
            seed, len(ref[seed]), mf, sf, mm, sm))
    passing = [sp for sp, v in verdict.items() if all(v) and len(v) == len(seeds)]
    print("speeds passing on every seed: %s" % ", ".join("%g" % s for s in sorted(passing)))
    acc = [sp for sp, v in accurate.items() if all(v) and len(v) == len(seeds)]
    print("(criteria 1-3 only, speed not required to hold: %s)" % ", ".join("%g" % s for s in sorted(acc)))
    others = [r for r in read_runs(args.out) if r["mode"] != "active"]
    if others:
        print()
        print("| mode | seed | speed | UTC | load before → after | final / flight-mean RPE [m] | detections used |"
              " collisions | reached speed | leader's fusion drops | wall [s] |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for r in others:
            print("| %s | %d | %g | %s | %s → %s | %s / %s | %s | %s | %s | %s | %.0f |" % (
                r["mode"], r["seed"], r["speed"], r["utc"], r["load_before"].split()[0], r["load_after"].split()[0],
                fmt(r.get("final")), fmt(r.get("mean")), r.get("detections_used") if r.get("detections_used") is not None else "—", r.get("collisions"),
                fmt(r.get("reached_speed"), "%.2f"), drops_text(r), r["wall_s"]))
    if args.svg:
        svg(args.svg, runs, ref, speeds, seeds)


def fmt(x, f="%.3f"):
    return "—" if x is None else f % x


def svg(path, runs, ref, speeds, seeds):
    """Final and flight-mean RPE against --speed (log2 axis), one panel per
    metric; per seed the 1x runs' mean ± spread as a band, each run a dot."""
    W, H, L, R, T, B, gap = 760, 330, 60, 130, 34, 45, 70
    pw = (W - L - R - gap) / 2.0
    colors = {1: "#1f77b4", 2: "#d62728", 3: "#2ca02c"}
    xs = sorted(set(speeds) | {1})
    x0, x1 = math.log2(xs[0]) - 0.4, math.log2(xs[-1]) + 0.4
    o = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="11">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%d" y="18" font-size="13">line4 launched, active: paper-RPE against --speed (bands: 1× mean ± spread)'
         '</text>' % L]
    for k, (idx, name) in enumerate(((0, "final"), (1, "flight mean"))):
        left = L + k * (pw + gap)
        vals = [r["final" if idx == 0 else "mean"] for r in runs if r.get("final") is not None]
        vals += [p[idx] for s in seeds for p in ref[s]]
        ymin, ymax = 0.0, max(vals) * 1.1
        lx = lambda x: left + (math.log2(x) - x0) / (x1 - x0) * pw
        ly = lambda y: H - B - (y - ymin) / (ymax - ymin) * (H - T - B)
        for s in seeds:
            m, sd = mean_std([p[idx] for p in ref[s]])
            o.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="%s" fill-opacity="0.15"/>' % (
                left, ly(m + sd), pw, max(1.0, ly(m - sd) - ly(m + sd)), colors.get(s, "#777")))
            o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="%s" stroke-opacity="0.5" '
                     'stroke-dasharray="4,3"/>' % (left, ly(m), left + pw, ly(m), colors.get(s, "#777")))
        o.append('<rect x="%.1f" y="%d" width="%.1f" height="%d" fill="none" stroke="black"/>' % (left, T, pw, H - T - B))
        for x in xs:
            o.append('<text x="%.1f" y="%d" text-anchor="middle">%g×</text>' % (lx(x), H - B + 14, x))
        step = 1.0 if ymax < 8 else 2.0
        y = 0.0
        while y <= ymax:
            o.append('<text x="%.1f" y="%.1f" text-anchor="end">%g</text>' % (left - 4, ly(y) + 4, y))
            o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#eee"/>' % (left, ly(y), left + pw, ly(y)))
            y += step
        o.append('<text x="%.1f" y="%d" text-anchor="middle">--speed (sim s per wall s); %s paper-RPE [m]</text>' % (
            left + pw / 2, H - 10, name))
        for s in seeds:
            c = colors.get(s, "#777")
            dx = (s - 2) * 0.06
            means = []
            for sp in xs:
                ys = [r["final" if idx == 0 else "mean"] for r in runs
                      if r["speed"] == sp and r["seed"] == s and r.get("final") is not None]
                for yv in ys:
                    o.append('<circle cx="%.1f" cy="%.1f" r="2.5" fill="%s" fill-opacity="0.6"/>' % (
                        lx(sp * 2 ** dx), ly(yv), c))
                if ys:
                    means.append((sp, sum(ys) / len(ys)))
            for p in DOC_1X.get(s, []):  # the documented 1x runs: hollow
                o.append('<circle cx="%.1f" cy="%.1f" r="2.5" fill="none" stroke="%s"/>' % (lx(2 ** dx), ly(p[idx]), c))
            if means:
                o.append('<polyline fill="none" stroke="%s" stroke-width="1.5" points="%s"/>' % (
                    c, " ".join("%.1f,%.1f" % (lx(sp * 2 ** dx), ly(m)) for sp, m in means)))
    for s in seeds:
        o.append('<text x="%d" y="%d" fill="%s">seed %d</text>' % (W - R + 10, T + 14 + 18 * (s - 1), colors.get(s), s))
    o.append('<text x="%d" y="%d" fill="#555">dots: runs</text>' % (W - R + 10, T + 80))
    o.append('<text x="%d" y="%d" fill="#555">hollow: 1× runs of</text>' % (W - R + 10, T + 96))
    o.append('<text x="%d" y="%d" fill="#555">docs/experiments.md</text>' % (W - R + 10, T + 110))
    o.append('<text x="%d" y="%d" fill="#555">line: mean per speed</text>' % (W - R + 10, T + 126))
    o.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(o) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--speeds", default="16,8,4,2,1")
    r.add_argument("--seeds", default="1,2,3")
    r.add_argument("--reps", type=int, default=2)
    r.add_argument("--first-rep", type=int, default=1)
    r.add_argument("--mode", default="active")
    r.add_argument("--max-minutes", type=float, default=0.0, help="stop starting runs after this long")
    r.add_argument("--out", default="out/speed")
    q = sub.add_parser("report")
    q.add_argument("out")
    q.add_argument("--svg")
    a = p.parse_args()
    if a.cmd == "run":
        cmd_run(a)
    else:
        cmd_report(a)


if __name__ == "__main__":
    main()
