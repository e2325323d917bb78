#!/usr/bin/env python3
"""Peer comparison: geardyn against scipy's solve_ivp on the Fig. 4 sweep.

The sweep of eq. (5) (Fig. 4's parameters, eps = 0.2 by default), W from 0.2 to 2.0 in
steps of 0.01, up then down. Both solvers run the same fixed number of periods per
point (default 60), start each point from the previous point's final state (the first
from the static state p = Fm + b, p' = 0), and measure p_a = (max p - min p) / 2 over
the last period.

- geardyn: `crates/analysis/examples/fixed_sweep.rs` (the engine with its default options:
  Magnus order 6, cell count from tol = 1e-12, exact extrema).
- scipy: `solve_ivp(method="DOP853", rtol=1e-10, atol=1e-12)` on each region's smooth
  field, with terminal event functions at the boundaries p = +-b, restarted in the new
  region at each event; extrema of the last period from events on p' = 0.

scipy is slow, so by default it runs a subset: every `--stride`-th point of each branch,
each started from the same state as geardyn's point (geardyn's final state of the
previous point), and its wall time is extrapolated per point to the whole sweep (the
output says so). `--stride 1` runs the full chained sweep with scipy (minutes).

`--accuracy N` then runs scipy at rtol = 1e-13, atol = 1e-15 as a reference at the N
points where the two differ most (all runs from geardyn's start state of the point),
and prints the p_a error of both solvers against it: where they disagree, which is
right (near W = 1.6 the orbit barely separates, and a step-end sign check misses the
shallow excursions).

Usage: python3 scripts/peer_bench.py [--case data/paper/fig04.json] [--eps 0.2]
       [--periods 60] [--stride 10] [--accuracy 6]
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def load_params(case_path, eps):
    with open(case_path) as f:
        case = json.load(f)
    m = case["params"]["mesh"]
    if case["model"] != "gear_pair" or m.get("mesh_damping", "constant") != "constant":
        sys.exit("peer_bench: only the gear pair with constant mesh damping (eq. 5)")
    if len(m["fah"]) != 1 or m.get("eps_ratios", [1.0]) != [1.0]:
        sys.exit("peer_bench: eq. (5) has one stiffness and one error harmonic")
    if any(x != 0.0 for x in m.get("fah_phases", [])):
        sys.exit("peer_bench: fah_phases must be 0")
    if "eps_phases" in m and m["eps_phases"] != [math.pi]:
        sys.exit("peer_bench: eps_phases must be the paper's pi (kappa = 1 - eps cos W t)")
    return {
        "eps": m["eps"] if eps is None else eps,
        "fm": m["fm"],
        "fah": m["fah"][0],
        "zeta": m["zeta"],
        "b": m["b"],
    }


# ---------------------------------------------------------------- geardyn


def build_geardyn():
    cmd = ["cargo", "build", "--release", "-q", "-p", "geardyn-analysis",
           "--example", "fixed_sweep", "--message-format=json"]
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    exe = None
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "fixed_sweep":
            exe = msg.get("executable") or exe
    if exe is None:
        sys.exit("peer_bench: could not find the fixed_sweep executable")
    return exe


def run_geardyn(exe, case, eps, a):
    cmd = [exe, case, "--set", f"eps={eps}", "--from", str(a.w_from), "--to", str(a.w_to),
           "--step", str(a.step), "--periods", str(a.periods)]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t0
    return json.loads(out), wall


# ---------------------------------------------------------------- scipy


class Eq5:
    """p'' + 2 zeta p' + kappa(t) f(p) = Fm + Fah W^2 cos W t, kappa = 1 - eps cos W t."""

    def __init__(self, prm, w):
        self.w = w
        self.eps, self.fm, self.zeta, self.b = prm["eps"], prm["fm"], prm["zeta"], prm["b"]
        self.force = prm["fah"] * w * w

    def side_of(self, p, v):
        b = self.b
        if p > b or (p == b and v > 0):
            return 1
        if p < -b or (p == -b and v < 0):
            return -1
        return 0

    def rhs(self, side):
        w, eps, fm, zeta, force = self.w, self.eps, self.fm, self.zeta, self.force
        off = {1: self.b, -1: -self.b}.get(side)

        if off is None:
            def f(t, y):
                return [y[1], fm + force * math.cos(w * t) - 2.0 * zeta * y[1]]
        else:
            def f(t, y):
                c = math.cos(w * t)
                return [y[1], fm + force * c - 2.0 * zeta * y[1] - (1.0 - eps * c) * (y[0] - off)]
        return f

    def events(self, side):
        """Terminal boundary events of a region: (function, side entered)."""
        b = self.b

        def ev(level, direction):
            def g(t, y):
                return y[0] - level
            g.terminal = True
            g.direction = direction
            return g

        if side == 1:
            return [(ev(b, -1), 0)]
        if side == -1:
            return [(ev(-b, 1), 0)]
        return [(ev(b, 1), 1), (ev(-b, -1), -1)]


def vzero(t, y):
    return y[1]


vzero.terminal = False
vzero.direction = 0


def scipy_point(prm, w, y0, periods, rtol, atol):
    """`periods` periods from y0 at t = 0: p_a over the last one, the final state, and the
    number of boundary crossings over all periods."""
    sys_ = Eq5(prm, w)
    period = 2.0 * math.pi / w
    y = np.array(y0, dtype=float)
    side = sys_.side_of(y[0], y[1])
    crossings = 0
    p_vals = []

    def integrate(t, t_end, y, side, extrema):
        nonlocal crossings
        if extrema:
            p_vals.append(y[0])
        while True:
            evs = sys_.events(side)
            funcs = [g for g, _ in evs] + ([vzero] if extrema else [])
            sol = solve_ivp(sys_.rhs(side), (t, t_end), y, method="DOP853",
                            rtol=rtol, atol=atol, events=funcs)
            if extrema:
                p_vals.extend(sol.y_events[-1][:, 0].tolist() if len(sol.y_events[-1]) else [])
            if sol.status == 1:
                hit = next(i for i in range(len(evs)) if len(sol.t_events[i]))
                t = sol.t_events[hit][-1]
                y = sol.y_events[hit][-1].copy()
                side = evs[hit][1]
                crossings += 1
                if extrema:
                    p_vals.append(y[0])
                continue
            if sol.status != 0:
                raise RuntimeError(f"solve_ivp failed at W = {w}: {sol.message}")
            y = sol.y[:, -1].copy()
            if extrema:
                p_vals.append(y[0])
            return y, side

    if periods > 1:
        y, side = integrate(0.0, (periods - 1) * period, y, side, False)
    y, side = integrate((periods - 1) * period, periods * period, y, side, True)
    p_a = 0.5 * (max(p_vals) - min(p_vals))
    return p_a, y.tolist(), crossings


# ---------------------------------------------------------------- main


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default=os.path.join(ROOT, "data", "paper", "fig04.json"))
    ap.add_argument("--eps", type=float, default=0.2)
    ap.add_argument("--from", dest="w_from", type=float, default=0.2)
    ap.add_argument("--to", dest="w_to", type=float, default=2.0)
    ap.add_argument("--step", type=float, default=0.01)
    ap.add_argument("--periods", type=int, default=60)
    ap.add_argument("--stride", type=int, default=10,
                    help="scipy runs every STRIDE-th point (1: the full chained sweep)")
    ap.add_argument("--accuracy", type=int, default=6,
                    help="reference runs (scipy rtol 1e-13) on this many subset points")
    a = ap.parse_args()
    prm = load_params(a.case, a.eps)

    exe = build_geardyn()
    gd, gd_wall = run_geardyn(exe, a.case, prm["eps"], a)
    gd_points = [("up", p) for p in gd["up"]] + [("down", p) for p in gd["down"]]
    n_total = len(gd_points)
    print(f"case {a.case}, eps = {prm['eps']}, W {a.w_from}..{a.w_to} step {a.step}, "
          f"up + down = {n_total} points, {a.periods} periods per point")
    print(f"geardyn: {gd_wall:.3f} s wall for the whole sweep (process; sweeps alone "
          f"{gd['wall_time_s']:.3f} s, of which engine setup {gd['setup_time_s']:.3f} s)")

    rtol, atol = 1e-10, 1e-12
    if a.stride <= 1:
        subset = list(range(n_total))
        t0 = time.perf_counter()
        results = []
        y = None
        for i, (_, p) in enumerate(gd_points):
            y0 = p["start"] if i == 0 else y
            p_a, y, nc = scipy_point(prm, p["omega"], y0, a.periods, rtol, atol)
            results.append(p_a)
        sp_wall = time.perf_counter() - t0
        sp_total = sp_wall
        how = "full chained sweep (each point from scipy's own previous final state)"
    else:
        subset = list(range(0, n_total, a.stride))
        t0 = time.perf_counter()
        results = []
        for i in subset:
            p = gd_points[i][1]
            p_a, _, _ = scipy_point(prm, p["omega"], p["start"], a.periods, rtol, atol)
            results.append(p_a)
        sp_wall = time.perf_counter() - t0
        sp_total = sp_wall / len(subset) * n_total
        how = (f"subset of {len(subset)} of {n_total} points (every {a.stride}th, each started "
               f"from geardyn's state at that point), wall time extrapolated per point "
               f"({sp_wall / len(subset):.3f} s per point)")
    print(f"scipy DOP853 (rtol {rtol:g}, atol {atol:g}, boundary events, restart per event): "
          f"{sp_total:.1f} s for the whole sweep; {how}")
    print(f"ratio scipy / geardyn wall time: {sp_total / gd_wall:.0f}x")

    dpa = [(abs(r - gd_points[i][1]["p_a"]), i) for r, i in zip(results, subset)]
    worst, wi = max(dpa)
    branch, wp = gd_points[wi]
    print(f"largest |dp_a| over the {len(subset)} compared points: {worst:.3e} "
          f"({branch} W = {wp['omega']:.2f}); median {np.median([d for d, _ in dpa]):.1e}")

    if a.accuracy > 0:
        # who is right where they differ most: both against a tight scipy reference, all
        # three started from geardyn's state at the point
        print(f"accuracy at the {a.accuracy} points of largest |dp_a|, against scipy at "
              f"rtol 1e-13, atol 1e-15 (all from geardyn's start state of the point):")
        err_gd, err_sp = [], []
        for _, i in sorted(dpa, reverse=True)[: a.accuracy]:
            branch, p = gd_points[i]
            ref, _, nc_ref = scipy_point(prm, p["omega"], p["start"], a.periods, 1e-13, 1e-15)
            sp, _, nc_sp = scipy_point(prm, p["omega"], p["start"], a.periods, rtol, atol)
            err_gd.append(abs(p["p_a"] - ref))
            err_sp.append(abs(sp - ref))
            print(f"  {branch:4} W = {p['omega']:.2f}: |p_a error| geardyn {err_gd[-1]:.1e}, "
                  f"scipy(rtol {rtol:g}) {err_sp[-1]:.1e}; crossings in {a.periods} periods: "
                  f"geardyn {p['crossings']}, scipy {nc_sp}, reference {nc_ref}")
        print(f"  max |p_a error|: geardyn {max(err_gd):.1e}, scipy(rtol {rtol:g}) {max(err_sp):.1e}")


if __name__ == "__main__":
    main()
