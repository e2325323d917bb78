#!/usr/bin/env python3
"""Compiled peer: geardyn against a numba-compiled DOP853 with exact event location.

The fixed-period protocol of `crates/analysis/examples/fixed_sweep.rs`: eq. (5) with
Fig. 4's parameters (eps = 0.2 by default), W from 0.2 to 2.0 in steps of 0.01, up then
down, `--periods` periods per point (default 301: 300 transient + 1 measured), each point
started at t = 0 from the previous point's final state (the first from geardyn's static
state), p_a = (max p - min p) / 2 over the last period.

The peer (this file, compiled by numba to machine code):
- DOP853 (Hairer's 8(5,3) pair, scipy's coefficients and step control: safety 0.9,
  factors 0.2..10, the same error norm) at rtol = 1e-10, atol = 1e-12 on each contact
  region's smooth field;
- boundary events p = +-b: a sign change of the boundary distance at a step end, or an
  interior dip of the cubic Hermite interpolant of (p, p') over the step (the shallow
  double crossings that a step-end test misses); each located by safeguarded Newton
  (g' = +-p', exact) on re-taken DOP853 steps from the step start, to |dt| <= 1e-14
  (geardyn's `time_tol`), and the integration restarted in the new region there;
- extrema of the last period where p' changes sign, located the same way.

It runs the whole chained sweep (every point, no extrapolation); the JIT compilation is
done before the clock starts. geardyn's `fixed_sweep` runs the same work in the same
process tree, one after the other, and the ratio of the two wall times is printed.

Accuracy: both are compared, point by point and from geardyn's start state of each point,
against the peer at rtol = 1e-13, atol = 1e-15 (the reference). A point where the
reference itself moves by more than 1e-8 between rtol 1e-12 and 1e-13 (a sensitive orbit:
chaos or a long transient through a near-grazing) is listed apart and left out of the
maximum.

Usage: python3 scripts/peer_numba.py [--case data/paper/fig04.json] [--eps 0.2]
       [--periods 301] [--no-accuracy]
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as dc

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_bench import ROOT, build_geardyn, load_params  # noqa: E402

NS = dc.N_STAGES
A = np.ascontiguousarray(dc.A[:NS, :NS])
B = np.ascontiguousarray(dc.B)
C = np.ascontiguousarray(dc.C[:NS])
E3 = np.ascontiguousarray(dc.E3)
E5 = np.ascontiguousarray(dc.E5)
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
TIME_TOL = 1e-14

# prm = [w, eps, fm, zeta, b, force]


@njit(cache=True, inline="always")
def rhs(t, p, v, side, prm):
    w, eps, fm, zeta, b, force = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5]
    c = math.cos(w * t)
    a = fm + force * c - 2.0 * zeta * v
    if side == 1:
        a -= (1.0 - eps * c) * (p - b)
    elif side == -1:
        a -= (1.0 - eps * c) * (p + b)
    return v, a


@njit(cache=True)
def step(t, y, f, h, side, prm, K, ynew):
    """One DOP853 step of size h from (t, y) with f = rhs(t, y): ynew, K[NS] = rhs(t+h, ynew);
    returns the error norm without the rtol/atol scale (the caller scales)."""
    K[0, 0] = f[0]
    K[0, 1] = f[1]
    for s in range(1, NS):
        d0 = 0.0
        d1 = 0.0
        for j in range(s):
            d0 += A[s, j] * K[j, 0]
            d1 += A[s, j] * K[j, 1]
        k0, k1 = rhs(t + C[s] * h, y[0] + h * d0, y[1] + h * d1, side, prm)
        K[s, 0] = k0
        K[s, 1] = k1
    s0 = 0.0
    s1 = 0.0
    for j in range(NS):
        s0 += B[j] * K[j, 0]
        s1 += B[j] * K[j, 1]
    ynew[0] = y[0] + h * s0
    ynew[1] = y[1] + h * s1
    k0, k1 = rhs(t + h, ynew[0], ynew[1], side, prm)
    K[NS, 0] = k0
    K[NS, 1] = k1


@njit(cache=True)
def error_norm(y, ynew, K, h, rtol, atol):
    e5n = 0.0
    e3n = 0.0
    for i in range(2):
        sc = atol + max(abs(y[i]), abs(ynew[i])) * rtol
        e5 = 0.0
        e3 = 0.0
        for j in range(NS + 1):
            e5 += E5[j] * K[j, i]
            e3 += E3[j] * K[j, i]
        e5n += (e5 / sc) ** 2
        e3n += (e3 / sc) ** 2
    if e5n == 0.0 and e3n == 0.0:
        return 0.0
    return abs(h) * e5n / math.sqrt((e5n + 0.01 * e3n) * 2.0)


@njit(cache=True)
def hermite_dip(d0, d1, s0, s1, h):
    """The lowest value of the cubic Hermite interpolant of (d0, s0), (d1, s1) on (0, h)
    and where it is (h when the minimum is at an end)."""
    c2 = (3.0 * (d1 - d0) / h - 2.0 * s0 - s1) / h
    c3 = (s0 + s1 - 2.0 * (d1 - d0) / h) / (h * h)
    best = min(d0, d1)
    at = h
    qa, qb, qc = 3.0 * c3, 2.0 * c2, s0
    cands = np.empty(2)
    nc = 0
    if abs(qa) < 1e-300:
        if qb != 0.0:
            cands[0] = -qc / qb
            nc = 1
    else:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            r = math.sqrt(disc)
            cands[0] = (-qb + r) / (2.0 * qa)
            cands[1] = (-qb - r) / (2.0 * qa)
            nc = 2
    for i in range(nc):
        s = cands[i]
        if 0.0 < s < h:
            val = d0 + s * (s0 + s * (c2 + s * c3))
            if val < best:
                best = val
                at = s
    return best, at


@njit(cache=True)
def locate(t, y, f, lo, hi, s_guess, side, prm, K, ytmp, which, sign, level):
    """Root in (lo, hi] of g(s) = distance (which = 0: sign * (p - level)) or p'
    (which = 1) at t + s, by Newton on re-taken DOP853 steps, kept inside the bracket
    (bisection when Newton leaves it). g(lo) > 0 >= g(hi) for the distance; for p' any
    sign change. Returns s."""
    s = min(max(s_guess, lo), hi)
    glo = 0.0
    for it in range(100):
        if s <= lo or s >= hi:
            s = 0.5 * (lo + hi)
        step(t, y, f, s, side, prm, K, ytmp)
        if which == 0:
            g = sign * (ytmp[0] - level)
            dg = sign * ytmp[1]
        else:
            g = ytmp[1]
            dg = K[NS, 1]
        if it == 0:
            # orientation of the bracket from the low end
            if which == 0:
                glo = 1.0
            else:
                glo = y[1] if y[1] != 0.0 else -g
        if g == 0.0:
            return s
        if (g > 0.0) == (glo > 0.0):
            lo = s
        else:
            hi = s
        if dg != 0.0:
            s_new = s - g / dg
        else:
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= TIME_TOL or hi - lo <= TIME_TOL:
            return s_new if lo <= s_new <= hi else s
        s = s_new
    return s


@njit(cache=True)
def run_periods(t, t_end, y, side, prm, rtol, atol, h, extrema, out):
    """Integrate from t to t_end (y changed in place). out = [crossings, pmax, pmin, h,
    side, steps]. Returns the side at t_end."""
    K = np.empty((NS + 1, 2))
    ynew = np.empty(2)
    ytmp = np.empty(2)
    f = np.empty(2)
    b = prm[4]
    f[0], f[1] = rhs(t, y[0], y[1], side, prm)
    if extrema:
        out[1] = max(out[1], y[0])
        out[2] = min(out[2], y[0])
    while t < t_end:
        hh = min(h, t_end - t)
        last = hh == t_end - t
        while True:
            step(t, y, f, hh, side, prm, K, ynew)
            en = error_norm(y, ynew, K, hh, rtol, atol)
            if en < 1.0:
                fac = MAX_FACTOR if en == 0.0 else min(MAX_FACTOR, SAFETY * en ** (-1.0 / 8.0))
                h_next = hh * fac
                break
            hh *= max(MIN_FACTOR, SAFETY * en ** (-1.0 / 8.0))
            last = False
        out[5] += 1
        # boundary events of this side: distance sign * (p - level) >= 0 inside
        best_s = 2.0 * hh
        best_to = 0
        best_sign = 0.0
        best_level = 0.0
        nb = 2 if side == 0 else 1
        for ib in range(nb):
            if side == 1:
                sign, level, to = 1.0, b, 0
            elif side == -1:
                sign, level, to = -1.0, -b, 0
            elif ib == 0:
                sign, level, to = -1.0, b, 1
            else:
                sign, level, to = 1.0, -b, -1
            d0 = sign * (y[0] - level)
            d1 = sign * (ynew[0] - level)
            s0 = sign * y[1]
            s1 = sign * ynew[1]
            lo = 0.0
            if d0 == 0.0:
                # on this boundary (just crossed in): the bracket starts where the Hermite
                # interpolant peaks, if the exact distance is positive there
                if s0 <= 0.0:
                    continue
                neg, lo = hermite_dip(-d0, -d1, -s0, -s1, hh)
                if lo >= hh:
                    lo = 0.5 * hh
                step(t, y, f, lo, side, prm, K, ytmp)
                if sign * (ytmp[0] - level) <= 0.0:
                    continue
            elif d0 < 0.0:
                continue
            hi = -1.0
            guess = hh
            if d1 <= 0.0:
                hi = hh
                guess = hh * d0 / (d0 - d1) if d0 > 0.0 else 0.5 * (lo + hh)
            else:
                low, at = hermite_dip(d0, d1, s0, s1, hh)
                if low <= 0.0 and lo < at < hh:
                    # check the dip on the exact step; a crossing before it if it is real
                    step(t, y, f, at, side, prm, K, ytmp)
                    if sign * (ytmp[0] - level) <= 0.0:
                        hi = at
                        guess = 0.5 * (lo + at)
            if hi > 0.0:
                s = locate(t, y, f, lo, hi, guess, side, prm, K, ytmp, 0, sign, level)
                if s < best_s:
                    best_s = s
                    best_to = to
                    best_sign = sign
                    best_level = level
        if best_s <= hh:
            # move to the crossing: extrema of the part before it first
            if extrema:
                scan_extrema(t, y, f, best_s, side, prm, K, ytmp, out)
            step(t, y, f, best_s, side, prm, K, ytmp)
            t += best_s
            y[0] = best_level  # on the boundary (the located root)
            y[1] = ytmp[1]
            side = best_to
            out[0] += 1
            f[0], f[1] = rhs(t, y[0], y[1], side, prm)
            h = h_next
            if extrema:
                out[1] = max(out[1], y[0])
                out[2] = min(out[2], y[0])
            continue
        if extrema:
            scan_extrema(t, y, f, hh, side, prm, K, ytmp, out)
        t = t_end if last else t + hh
        y[0] = ynew[0]
        y[1] = ynew[1]
        # the field at the step end (K may hold an event check's trial step by now)
        f[0], f[1] = rhs(t, y[0], y[1], side, prm)
        if extrema:
            out[1] = max(out[1], y[0])
            out[2] = min(out[2], y[0])
        if not last:
            h = h_next
    out[3] = h
    out[4] = side
    return side


@njit(cache=True)
def scan_extrema(t, y, f, hh, side, prm, K, ytmp, out):
    """p at every zero of p' inside (0, hh] from (t, y)."""
    step(t, y, f, hh, side, prm, K, ytmp)
    v0 = y[1]
    v1 = ytmp[1]
    if v0 != 0.0 and (v0 > 0.0) != (v1 > 0.0):
        s = locate(t, y, f, 0.0, hh, hh * v0 / (v0 - v1), side, prm, K, ytmp, 1, 0.0, 0.0)
        step(t, y, f, s, side, prm, K, ytmp)
        out[1] = max(out[1], ytmp[0])
        out[2] = min(out[2], ytmp[0])


@njit(cache=True)
def side_of(p, v, b):
    if p > b or (p == b and v > 0.0):
        return 1
    if p < -b or (p == -b and v < 0.0):
        return -1
    return 0


@njit(cache=True)
def point(prm, y0, periods, rtol, atol, out):
    """`periods` periods from y0 at t = 0: returns p_a of the last one; y0 becomes the
    final state; out as in run_periods (crossings summed)."""
    w = prm[0]
    period = 2.0 * math.pi / w
    side = side_of(y0[0], y0[1], prm[4])
    out[0] = 0.0
    out[5] = 0.0
    h = 0.01 * period
    if periods > 1:
        side = run_periods(0.0, (periods - 1) * period, y0, side, prm, rtol, atol, h,
                           False, out)
        h = out[3]
    out[1] = -1e300
    out[2] = 1e300
    run_periods((periods - 1) * period, periods * period, y0, side, prm, rtol, atol, h,
                True, out)
    return 0.5 * (out[1] - out[2])


@njit(cache=True)
def sweep(ws, base, y_start, periods, rtol, atol, p_a, ends, crossings):
    """The chained sweep over ws (each point from the previous final state)."""
    prm = base.copy()
    y = y_start.copy()
    out = np.zeros(6)
    steps = 0.0
    for i in range(ws.shape[0]):
        w = ws[i]
        prm[0] = w
        prm[5] = base[5] * w * w
        p_a[i] = point(prm, y, periods, rtol, atol, out)
        ends[i, 0] = y[0]
        ends[i, 1] = y[1]
        crossings[i] = out[0]
        steps += out[5]
    return steps


def base_prm(prm):
    return np.array([0.0, prm["eps"], prm["fm"], prm["zeta"], prm["b"], prm["fah"]])


def run_sweep(prm, ws, y0, periods, rtol, atol):
    n = len(ws)
    p_a, ends, crossings = np.zeros(n), np.zeros((n, 2)), np.zeros(n)
    t0 = time.perf_counter()
    steps = sweep(np.array(ws), base_prm(prm), np.array(y0, dtype=float), periods, rtol,
                  atol, p_a, ends, crossings)
    return p_a, ends, crossings, steps, time.perf_counter() - t0


def one_point(prm, w, y0, periods, rtol, atol):
    p_a, _, crossings, _, _ = run_sweep(prm, [w], y0, periods, rtol, atol)
    return p_a[0], crossings[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default=os.path.join(ROOT, "data", "paper", "fig04.json"))
    ap.add_argument("--eps", type=float, default=0.2)
    ap.add_argument("--from", dest="w_from", type=float, default=0.2)
    ap.add_argument("--to", dest="w_to", type=float, default=2.0)
    ap.add_argument("--step", type=float, default=0.01)
    ap.add_argument("--periods", type=int, default=301)
    ap.add_argument("--no-accuracy", action="store_true",
                    help="skip the reference runs (rtol 1e-12 and 1e-13 at every point)")
    a = ap.parse_args()
    prm = load_params(a.case, a.eps)
    rtol, atol = 1e-10, 1e-12

    exe = build_geardyn()
    # JIT-compile (or load the cache) before any clock
    run_sweep(prm, [1.0], [prm["fm"] + prm["b"], 0.0], 2, rtol, atol)

    cmd = [exe, a.case, "--set", f"eps={prm['eps']}", "--from", str(a.w_from), "--to",
           str(a.w_to), "--step", str(a.step), "--periods", str(a.periods)]
    load_before = os.getloadavg()[0]
    t0 = time.perf_counter()
    gd = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    gd_wall = time.perf_counter() - t0
    pts = [("up", p) for p in gd["up"]] + [("down", p) for p in gd["down"]]
    up_ws = [p["omega"] for p in gd["up"]]
    down_ws = [p["omega"] for p in gd["down"]]

    # the peer's chained sweep: up from geardyn's first start state, down from the up end
    pa_up, ends_up, cr_up, st_up, wall_up = run_sweep(prm, up_ws, gd["up"][0]["start"],
                                                      a.periods, rtol, atol)
    pa_dn, _, cr_dn, st_dn, wall_dn = run_sweep(prm, down_ws, ends_up[-1], a.periods, rtol,
                                                atol)
    nb_wall = wall_up + wall_dn
    load_after = os.getloadavg()[0]

    print(f"case {a.case}, eps = {prm['eps']}, W {a.w_from}..{a.w_to} step {a.step}, "
          f"up + down = {len(pts)} points, {a.periods} periods per point, both chained")
    print(f"geardyn fixed_sweep: {gd_wall:.3f} s wall (process; sweeps alone "
          f"{gd['wall_time_s']:.3f} s, of which engine setup {gd['setup_time_s']:.3f} s)")
    print(f"numba DOP853 (rtol {rtol:g}, atol {atol:g}, exact events): {nb_wall:.3f} s wall "
          f"({int(st_up + st_dn)} accepted steps, "
          f"{int(cr_up.sum() + cr_dn.sum())} crossings; geardyn "
          f"{sum(p['crossings'] for _, p in pts)} crossings)")
    print(f"ratio numba / geardyn wall time: {nb_wall / gd_wall:.1f}x "
          f"(sweeps alone: {nb_wall / gd['wall_time_s']:.1f}x); "
          f"load average {load_before:.2f} before, {load_after:.2f} after")
    # the peer at the accuracy geardyn reaches (rtol 1e-12: the errors below)
    _, e12, _, _, w12u = run_sweep(prm, up_ws, gd["up"][0]["start"], a.periods, 1e-12, 1e-14)
    w12d = run_sweep(prm, down_ws, e12[-1], a.periods, 1e-12, 1e-14)[4]
    print(f"numba DOP853 at rtol 1e-12, atol 1e-14: {w12u + w12d:.3f} s wall: "
          f"{(w12u + w12d) / gd_wall:.1f}x geardyn")
    chained = np.concatenate([pa_up, pa_dn])
    gd_pa = np.array([p["p_a"] for _, p in pts])
    dpa = np.abs(chained - gd_pa)
    print(f"chained sweeps: |p_a(numba) - p_a(geardyn)| median {np.median(dpa):.1e}, "
          f"max {dpa.max():.1e}, > 1e-6 at {int((dpa > 1e-6).sum())} points")

    if a.no_accuracy:
        return
    # every point from geardyn's start state: geardyn, the peer at rtol 1e-10, and the
    # reference at 1e-13 (1e-12 to see which points are sensitive)
    err_gd, err_nb, err_12, sensitive = [], [], [], []
    for (branch, p) in pts:
        ref, _ = one_point(prm, p["omega"], p["start"], a.periods, 1e-13, 1e-15)
        ref12, _ = one_point(prm, p["omega"], p["start"], a.periods, 1e-12, 1e-14)
        nb, _ = one_point(prm, p["omega"], p["start"], a.periods, rtol, atol)
        if abs(ref - ref12) > 1e-8:
            sensitive.append((branch, p["omega"], ref, ref12, p["p_a"], nb))
            continue
        err_gd.append((abs(p["p_a"] - ref), branch, p["omega"]))
        err_nb.append((abs(nb - ref), branch, p["omega"]))
        err_12.append((abs(ref12 - ref), branch, p["omega"]))
    eg = np.array([e for e, _, _ in err_gd])
    en = np.array([e for e, _, _ in err_nb])
    print(f"accuracy against the peer at rtol 1e-13, atol 1e-15, every point from geardyn's "
          f"start state ({len(err_gd)} points; {len(sensitive)} sensitive ones apart):")
    wg, wn = max(err_gd), max(err_nb)
    print(f"  geardyn: |p_a error| median {np.median(eg):.1e}, max {wg[0]:.1e} "
          f"({wg[1]} W = {wg[2]:.2f})")
    print(f"  numba DOP853 rtol {rtol:g}: median {np.median(en):.1e}, max {wn[0]:.1e} "
          f"({wn[1]} W = {wn[2]:.2f})")
    w12 = max(err_12)
    print(f"  numba DOP853 rtol 1e-12: median {np.median([e for e, _, _ in err_12]):.1e}, "
          f"max {w12[0]:.1e} ({w12[1]} W = {w12[2]:.2f})")
    for branch, w, ref, ref12, g, nb in sensitive:
        print(f"  sensitive {branch:4} W = {w:.2f}: reference {ref:.9f} (rtol 1e-12: "
              f"{ref12:.9f}), geardyn {g:.9f}, numba {nb:.9f}")


if __name__ == "__main__":
    main()
