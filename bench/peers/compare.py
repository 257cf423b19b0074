#!/usr/bin/env python3
"""vbi against VBI-2D (D. Cantero, github.com/DanielCanteroNTNU/VBI-2D) on
the cases of bench/peers/*.json: the same physics first, then the time.

Run by bench/peers/run.sh, which prepares the Octave side (see there). For
each case, in rounds A B C A B C ... after one warm-up round (a drift of the
shared machine's speed falls on all alike): VBI-2D under Octave, `vbi run`
with the fem solver, `vbi run` with the modal solver (10 modes). Each run is
a whole process: wall time from fork to exit and CPU time (user + system of
all its threads, from wait4). Solver time is the CPU time (Octave's
cputime) of VBI-2D's coupled solver call and vbi's timing.integration_s
(--json; wall time, but short, so its minimum is close to its CPU time). Every figure is the
minimum over the rounds; a ratio is VBI-2D's minimum over vbi's.

Physics: the peak downward mid-span deflection of VBI-2D and of vbi fem
must agree within PEAK_TOL (relative), else the timing is not printed and the
exit status is 1. vbi modal is a truncated model (10 modes and static
correction); its difference is printed, not bounded.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

# Both programs discretise the same beam with the same two-node Hermite
# elements and consistent mass, integrate the same coupled equations with
# Newmark's average acceleration at the same dt and Rayleigh coefficients,
# tyres bilateral with the same convective dashpot term. What remains is
# round-off (seen at 1e-10) and, in a01, vbi's stiff link for VBI-2D's hinge
# (1e-9 at 1e11 N/m). 1e-6 is 1000 times those and 30 times below the
# smallest modelling difference tried: dropping the dashpot's convective
# term (VBI-2D's include_coriolis = 0) moves a01's peak by 3.0e-5.
PEAK_TOL = 1e-6

CASES = [  # vbi config, peer_case.m name
    ("v01_sprung_mass", "v01"),
    ("force", "force"),
    ("a01_five_axle", "a01"),
]
MODAL = ["--set", "analysis.solver=modal", "--set", "analysis.modes=10"]


def timed(cmd, env=None):
    """Run cmd as a whole process: (stdout, wall s, cpu s), the CPU time from
    the kernel's accounting of the child (wait4)."""
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        fd = os.open(os.devnull, os.O_WRONLY)
        out = os.open(TMP_OUT, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(out, 1)
        os.dup2(fd, 2)
        try:
            os.execvpe(cmd[0], cmd, env if env is not None else os.environ)
        finally:
            os._exit(127)
    _, status, ru = os.wait4(pid, 0)
    wall = time.perf_counter() - t0
    with open(TMP_OUT) as f:
        out = f.read()
    if status != 0:
        sys.exit("compare: %s failed (status %d)" % (" ".join(cmd), status))
    return out, wall, ru.ru_utime + ru.ru_stime


def parse_peer(out):
    """Fields of the last 'case ...' or 'scan ...' line of peer_run/peer_scan."""
    for line in reversed(out.splitlines()):
        f = line.split()
        if f and f[0] in ("case", "scan"):
            return {f[i]: f[i + 1] for i in range(0, len(f) - 1, 2)}
    sys.exit("compare: no result line from VBI-2D:\n" + out[-1000:])


def case_rounds(cmds, rounds, peer, env_of):
    """Each command of cmds once per round, interleaved, after a warm-up
    round: {key: [(wall, cpu, solver, peak), ...]}. The command named peer
    prints parse_peer's fields; the others are `vbi run --json`."""
    res = {k: [] for k in cmds}
    for r in range(rounds + 1):
        for k, c in cmds.items():
            out, wall, cpu = timed(c, env_of(k))
            if k == peer:
                f = parse_peer(out)
                peak, solver = float(f["peak_mid_m"]), float(f["solver_cpu_s"])
            else:
                d = json.loads(out)
                peak = d["deflection"]["down"]["dynamic_max"]
                solver = d["timing"]["integration_s"]
            if r > 0:  # round 0 is the warm-up
                res[k].append((wall, cpu, solver, peak))
    return res


def rel(a, b):
    return abs(a - b) / abs(b)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vbi", required=True)
    ap.add_argument("--dir", required=True, help="bench/peers")
    ap.add_argument("--octave", help="octave-cli command (peer side)")
    ap.add_argument("--octave-path", action="append", default=[],
                    help="folders for Octave's path (-p)")
    ap.add_argument("--vbi2d", help="VBI-2D checkout")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--scan-rounds", type=int, default=2)
    ap.add_argument("--scan", default="10:30:1.25", help="m/s FROM:TO:STEP")
    ap.add_argument("--mdyn", help="MDyn checkout (peer side of the MDyn cases)")
    ap.add_argument("--mdyn-python", default="/usr/bin/python3")
    ap.add_argument("--mdyn-path", default="", help="PYTHONPATH for MDyn (shims)")
    a = ap.parse_args()
    peer = a.octave is not None
    env = dict(os.environ)
    env["OPENBLAS_NUM_THREADS"] = "1"  # one thread each, as vbi run
    if peer:
        env["VBI2D"] = a.vbi2d
        octave = [a.octave, "-q", "--norc"]
        for p in a.octave_path:
            octave += ["-p", p]
    failed = False
    print("load average %s on %d CPUs" % (" ".join(open("/proc/loadavg").read().split()[:3]),
                                          os.cpu_count()))
    for cfg, name in CASES:
        path = os.path.join(a.dir, cfg + ".json")
        cmds = {"fem": [a.vbi, "run", path, "--json"],
                "modal": [a.vbi, "run", path, "--json"] + MODAL}
        if peer:
            cmds["VBI-2D"] = octave + [os.path.join(a.dir, "octave", "peer_run.m"), name]
        res = case_rounds(cmds, a.rounds, "VBI-2D", lambda k: env)
        print("== %s (bench/peers/%s.json), %d rounds" % (name, cfg, a.rounds))
        for k, v in res.items():
            print("  %-7s peak %.12e m  process wall %9.4f s  cpu %9.4f s (median %9.4f)  solver %9.6f s"
                  % (k, v[0][3], min(x[0] for x in v), min(x[1] for x in v),
                     statistics.median(x[1] for x in v), min(x[2] for x in v)))
        if not peer:
            continue
        pk = res["VBI-2D"][0][3]
        d_fem, d_modal = rel(res["fem"][0][3], pk), rel(res["modal"][0][3], pk)
        ok = d_fem <= PEAK_TOL
        print("  peak: fem - VBI-2D %.2e relative (bound %.0e: %s), modal - VBI-2D %.2e"
              % (d_fem, PEAK_TOL, "agree" if ok else "DISAGREE", d_modal))
        if not ok:
            failed = True
            continue
        for k in ("fem", "modal"):
            print("  VBI-2D / vbi %-5s process cpu %6.0f x  wall %6.0f x  solver %6.0f x"
                  % (k, min(x[1] for x in res["VBI-2D"]) / min(x[1] for x in res[k]),
                     min(x[0] for x in res["VBI-2D"]) / min(x[0] for x in res[k]),
                     min(x[2] for x in res["VBI-2D"]) / min(x[2] for x in res[k])))
    # The speed scan of v01: vbi scan (fem, one thread) against VBI-2D's
    # calculation at each speed in one Octave process.
    lo, hi, step = a.scan.split(":")
    path = os.path.join(a.dir, "v01_sprung_mass.json")
    cmds = {"vbi scan": [a.vbi, "scan", path, "--speeds", a.scan, "--threads", "1",
                         "--output", "deflection.dynamic_max", "--json"]}
    if peer:
        cmds["VBI-2D"] = octave + [os.path.join(a.dir, "octave", "peer_scan.m"),
                                   "v01", lo, hi, step]
    res = {k: [] for k in cmds}
    outs = {}
    for r in range(a.scan_rounds + 1):
        for k, c in cmds.items():
            out, wall, cpu = timed(c, env)
            outs[k] = out
            if r > 0:
                res[k].append((wall, cpu))
    print("== scan of v01 over %s m/s, %d rounds" % (a.scan, a.scan_rounds))
    for k, v in res.items():
        print("  %-8s process wall %9.4f s  cpu %9.4f s" % (k, min(x[0] for x in v),
                                                          min(x[1] for x in v)))
    if peer:
        # VBI-2D fits a whole number of steps into each crossing, so its dt
        # is 1 ms only where the crossing lasts a whole number of ms; vbi
        # scan keeps 1 ms. The peaks are compared as they come, and against
        # `vbi run` at VBI-2D's dt of that speed, within PEAK_TOL.
        vbi_peaks = json.loads(outs["vbi scan"])["deflection_max"]
        lines = [l.split() for l in outs["VBI-2D"].splitlines() if l.startswith("speed ")]
        worst, worst_dt, worst_same = 0.0, 0.0, 0.0
        for l, vp in zip(lines, vbi_peaks):
            f = {l[i]: l[i + 1] for i in range(0, len(l) - 1, 2)}
            pk = float(f["peak_mid_m"])
            worst = max(worst, rel(vp, pk))
            worst_dt = max(worst_dt, rel(float(f["dt"]), 1e-3))
            d = json.loads(timed([a.vbi, "run", path, "--json", "--set", "vehicle.speed=" + f["speed"],
                                  "--set", "analysis.dt=" + f["dt"]], env)[0])
            worst_same = max(worst_same, rel(d["deflection"]["down"]["dynamic_max"], pk))
        ok = len(lines) == len(vbi_peaks) and worst_same <= PEAK_TOL
        print("  peaks: %d speeds; vbi scan (dt 1 ms) - VBI-2D up to %.2e relative, VBI-2D's dt"
              " being up to %.1e shorter; vbi run at VBI-2D's dt - VBI-2D up to %.2e (bound %.0e: %s)"
              % (len(lines), worst, worst_dt, worst_same, PEAK_TOL, "agree" if ok else "DISAGREE"))
        if ok:
            print("  VBI-2D / vbi scan: process cpu %6.0f x  wall %6.0f x"
                  % (min(x[1] for x in res["VBI-2D"]) / min(x[1] for x in res["vbi scan"]),
                     min(x[0] for x in res["VBI-2D"]) / min(x[0] for x in res["vbi scan"])))
        else:
            failed = True
    failed |= mdyn_cases(a, env)
    print("load average %s" % " ".join(open("/proc/loadavg").read().split()[:3]))
    return 1 if failed else 0


# MDyn (A. Camara, github.com/AlfredoCamaraC/MDyn): modal superposition with
# mode shapes from a file, here vbi's own modes of the same beam. MDyn
# interpolates a mode linearly between nodes, vbi with the element's cubic:
# on the first mode, which carries the peak, that differs by at most
# (h^2/8)(pi/L)^2 = 1.2e-4 relative (h = 0.4 m, L = 40 m); halving MDyn's h
# cuts the difference 4.3 times (bench/peers/README.md). So a force must
# agree within MDYN_FORCE_TOL at any dt.
MDYN_FORCE_TOL = 1.2e-4
# The quarter car: MDyn integrates the vehicle over a step with the deck
# response of the step before (staggered, first order in dt). Its peak moves
# by 4.6e-4 from dt = 1 ms to 0.1 ms (by 4.3e-3 from 10 ms), so at 1 ms its
# coupling error is about 4.6e-4 x 10/9 = 5.1e-4; with the interpolation's
# 1.2e-4 and vbi's own 2e-5 the two may differ by 6.5e-4 at 1 ms: bound 7e-4
# there. At MDyn's own 10 ms the difference (about 4.7e-3) is MDyn's
# coupling error; it is printed, not bounded.
MDYN_QUARTER_TOL_1MS = 7e-4
MDYN_CASES = [("mdyn_force", "force"), ("mdyn_quarter", "quarter")]
MDYN_DTS = ["0.01", "0.001"]


def mdyn_cases(a, env):
    failed = False
    for cfg, name in MDYN_CASES:
        path = os.path.join(a.dir, cfg + ".json")
        peer = a.mdyn is not None
        if peer:
            modes = json.loads(timed([a.vbi, "modes", path, "--count", "10", "--json"], env)[0])
            shapes = os.path.join(os.environ.get("TMPDIR", "/tmp"), "modes-" + name)
            timed([a.vbi, "modes", path, "--count", "10", "--out", shapes], env)
            penv = dict(env)
            penv["MDYN_FREQ_HZ"] = ",".join(repr(v) for v in modes["frequencies_hz"])
            penv["MDYN_XI"] = ",".join(repr(v) for v in modes["damping_ratios"])
            penv["PYTHONPATH"] = a.mdyn_path
            penv["MPLBACKEND"] = "Agg"
        for dt in MDYN_DTS:
            cmds = {"modal": [a.vbi, "run", path, "--json", "--set", "analysis.dt=" + dt]}
            if peer:
                cmds["MDyn"] = [a.mdyn_python, os.path.join(a.dir, "mdyn", "mdyn_run.py"), a.mdyn,
                                os.path.join(shapes, "mode_shapes.csv"), name, dt]
            res = case_rounds(cmds, a.rounds, "MDyn", lambda k: penv if k == "MDyn" else env)
            print("== MDyn case %s (bench/peers/%s.json), dt %s s, %d rounds" % (name, cfg, dt, a.rounds))
            for k, v in res.items():
                print("  %-7s peak %.12e m  process wall %9.4f s  cpu %9.4f s (median %9.4f)  solver %9.6f s"
                      % (k, v[0][3], min(x[0] for x in v), min(x[1] for x in v),
                         statistics.median(x[1] for x in v), min(x[2] for x in v)))
            if not peer:
                continue
            d = rel(res["modal"][0][3], res["MDyn"][0][3])
            tol = MDYN_FORCE_TOL if name == "force" else (MDYN_QUARTER_TOL_1MS if dt == "0.001" else None)
            ok = tol is None or d <= tol
            print("  peak: vbi modal - MDyn %.2e relative (%s)" % (
                d, "not bounded at this dt: MDyn's coupling error" if tol is None else
                "bound %.1e: %s" % (tol, "agree" if ok else "DISAGREE")))
            if not ok:
                failed = True
                continue
            print("  MDyn / vbi modal  process cpu %6.0f x  wall %6.0f x  solver %6.0f x (MDyn: CPU of its"
                  " matrices and time loop; vbi: wall of its integration)"
                  % (min(x[1] for x in res["MDyn"]) / min(x[1] for x in res["modal"]),
                     min(x[0] for x in res["MDyn"]) / min(x[0] for x in res["modal"]),
                     min(x[2] for x in res["MDyn"]) / min(x[2] for x in res["modal"])))
    return failed


TMP_OUT = os.path.join(os.environ.get("TMPDIR", "/tmp"), "vbi-peers-%d.out" % os.getpid())

if __name__ == "__main__":
    try:
        sys.exit(main())
    finally:
        if os.path.exists(TMP_OUT):
            os.remove(TMP_OUT)
