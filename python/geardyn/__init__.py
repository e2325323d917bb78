"""geardyn from Python: a thin layer over the Rust crates geardyn-analysis/-model.

Every function takes a case: a shipped name (``'fig04'``, see :func:`case_names`), a path
to a case file, or a dict as returned by :func:`load_case`; keyword arguments not named
in the signature are parameter overrides (the CLI's ``--set NAME=VALUE``, e.g.
``eps=0.2``), except ``tol``, ``steady_tol`` and ``max_periods``, the solver settings
(the CLI's ``--tol``, ``--steady-tol``, ``--max-periods``, same defaults). W (``omega``) is the dimensionless mesh frequency.

Bad input raises ``ValueError`` with the CLI's message (naming the field); a failure of
the computation raises :class:`SolverError` (a ``RuntimeError``), whose ``partial``
attribute holds the document computed up to the failure where there is one. The GIL
is released while Rust computes.
"""

import json
import os

import numpy as np

from . import _native
from ._native import SolverError

__all__ = [
    "SolverError",
    "case_names",
    "load_case",
    "simulate",
    "sweep",
    "branch",
    "cascade",
    "jumps",
    "floquet_map",
    "chart",
    "table",
]


def case_names():
    """Names of the shipped cases: the paper's (``'fig03'`` ... ``'fig14'``,
    ``'kappa-quarter/fig10'``, ...) and the user-defined systems of ``data/systems``
    (``'two-stage'``, ``'systems/fig04'``, ...)."""
    return list(_native.case_names())


def _case_arg(case):
    if isinstance(case, dict):
        return json.dumps(case)
    if isinstance(case, (str, os.PathLike)):
        return os.fspath(case)
    raise ValueError(
        f"case: expected a case name, a path or a dict from load_case, got {type(case).__name__}"
    )


def _sets(sets):
    out = []
    for k, v in sets.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ValueError(f"--set {k}: {v!r} is not a number")
        out.append((k, float(v)))
    return out


_SOLVER = {"tol": 1e-12, "steady_tol": 1e-10, "max_periods": 3000}


def _opts(sets):
    """Pop the solver settings (the CLI's ``--tol``, ``--steady-tol``, ``--max-periods``)
    out of ``sets``; the rest are parameter overrides."""
    o = {k: sets.pop(k, d) for k, d in _SOLVER.items()}
    for k in ("tol", "steady_tol"):
        if isinstance(o[k], bool) or not isinstance(o[k], (int, float, np.integer, np.floating)):
            raise ValueError(f"--{k.replace('_', '-')}: {o[k]!r} is not a number")
    mp = o["max_periods"]
    if isinstance(mp, bool) or not isinstance(mp, (int, np.integer)) or mp < 0:
        raise ValueError(f"--max-periods: {mp!r} is not a non-negative integer")
    return (float(o["tol"]), float(o["steady_tol"]), int(mp))


def _fail(doc, message):
    err = SolverError(message)
    err.partial = doc
    raise err


def _stop_reason(doc):
    """Why a branch did not reach its end (``None`` when it did, or when a switched
    branch merged back, ``period_reduced``, or closed): the CLI exits 1 on these."""
    status = doc.get("status")
    if status in ("failed", "unbounded"):
        return f"{doc.get('reason')} (last point at {doc.get('last_param')})"
    if status == "max_steps":
        return f"{doc.get('reason')}"
    return None


def load_case(name_or_path, **sets):
    """The case as a dict (name, model, params, figure ...), with ``sets`` applied and
    validated. Pass it back to the other functions as ``case``."""
    return json.loads(_native.load_case(_case_arg(name_or_path), _sets(sets)))


def simulate(case, omega=None, periods=2, samples=64, transient=False, **sets):
    """Steady state at W = ``omega`` (the case's by default) marched from the static
    state, and a time history of ``periods`` mesh periods at ``samples`` per period.

    Returns a dict: ``steady`` (p_a, p_m, ... of the orbit), ``natural_frequencies``,
    ``t`` (numpy array), ``series`` (name -> numpy array: ``p``, ``p_dot``; ``y1``,
    ``y2`` ... for three degrees of freedom), ``crossings`` and the run's ``stats``.
    """
    opts = _opts(sets)
    if omega is not None:
        sets = dict(sets, omega=omega)
    doc = json.loads(
        _native.simulate(_case_arg(case), _sets(sets), opts, int(periods), int(samples), bool(transient))
    )
    hist = doc.pop("history")
    doc["t"] = np.asarray(hist["t"], dtype=float)
    doc["series"] = {k: np.asarray(v, dtype=float) for k, v in hist["series"].items()}
    doc["natural_frequencies"] = np.asarray(doc["natural_frequencies"], dtype=float)
    return doc


_SWEEP_COLUMNS = ("omega", "p_a", "p_m", "p_max", "p_min", "p_rms", "crossings_per_period", "residual")


def _columns(points, names):
    return {n: np.asarray([p[n] for p in points], dtype=float) for n in names}


def sweep(case, from_=None, to=None, step=0.01, direction="both", **sets):
    """Carry-sweeps in W from ``from_`` to ``to`` (the figure's range by default): each
    steady state starts from the previous one, upward, downward or both.

    Returns a dict with ``up`` and ``down``, each a dict of numpy arrays (``omega``,
    ``p_a``, ``p_m``, ``p_max``, ``p_min``, ``p_rms``, ``crossings_per_period``,
    ``residual``) in sweep order, ``points`` (the full per-point records), ``grid`` and
    the case's ``params``. A failed point raises :class:`SolverError`.
    """
    if direction not in ("up", "down", "both"):
        raise ValueError(f'direction {direction!r}: expected "up", "down" or "both"')
    opts = _opts(sets)
    doc = json.loads(
        _native.sweep(_case_arg(case), _sets(sets), opts, from_, to, float(step), direction)
    )
    for d in ("up", "down"):
        pts = doc.pop(d)
        doc[d] = _columns(pts, _SWEEP_COLUMNS) if pts else None
        doc[d + "_points"] = pts
    if doc["status"] == "failed":
        f = doc["failure"]
        _fail(doc, f"{f['direction']} sweep: {f['reason']}")
    return doc


def _multipliers(points):
    return [np.asarray([complex(re, im) for re, im in p["multipliers"]], dtype=complex) for p in points]


def branch(case, from_=None, to=None, param="omega", period=1, **sets):
    """The branch of periodic orbits of ``period`` forcing periods in ``param`` over
    ``[from_, to]`` (the figure's W range by default), by pseudo-arclength continuation.

    Returns a dict: ``points`` (numpy arrays ``value`` (of ``param``), ``p_a``, ``p_m``, ``p_max``,
    ``p_min``, ``stable`` (bool), ``multipliers`` (complex, one row per point, largest
    modulus first)), ``special_points`` (list of dicts: kind, value, p_a, multipliers as
    complex ...), ``status`` and ``stats``. A failed continuation raises
    :class:`SolverError`.
    """
    opts = _opts(sets)
    doc = json.loads(
        _native.branch(_case_arg(case), _sets(sets), opts, from_, to, str(param), int(period))
    )
    _branch_arrays(doc, doc["param"])
    reason = _stop_reason(doc)
    if reason is not None:
        _fail(doc, f"branch: {reason}")
    return doc


def _branch_arrays(br, name):
    """A branch's points as numpy columns (``points``; the records stay in
    ``point_records``) and its special points flattened, in place."""
    pts = br.pop("points")
    cols = _columns(pts, ("p_a", "p_m", "p_max", "p_min", "residual"))
    cols["value"] = np.asarray([p[name] for p in pts], dtype=float)
    cols["stable"] = np.asarray([p["stable"] for p in pts], dtype=bool)
    cols["multipliers"] = np.asarray(_multipliers(pts), dtype=complex).reshape(len(pts), -1)
    br["points"] = cols
    br["point_records"] = pts
    specials = []
    for sp in br["special_points"]:
        flat = dict(sp.get("data", {}), kind=sp["kind"], value=sp[name])
        flat["multipliers"] = np.asarray([complex(re, im) for re, im in flat.get("multipliers", [])], dtype=complex)
        specials.append(flat)
    br["special_points"] = specials


def cascade(case, depth=3, from_=None, to=None, param="omega", period=1, **sets):
    """The period-doubling cascade (the CLI's ``branch --cascade DEPTH``): the
    ``period`` branch over ``[from_, to]`` (the case's W range by default), at each of its
    period doublings the doubled branch switched there and continued both ways until it
    merges back or closes, and so on down to ``depth`` levels (1 to 5).

    Returns a dict: ``branches`` (each as :func:`branch` returns it, plus ``index``,
    ``level``, ``parent``, ``period`` and ``backward_points``), ``doublings`` (each
    doubling and the branch switched there, ``child``, or why not) and ``jumps`` (folds
    that end a stable segment of any branch, with where they land), the same as the
    CLI's ``geardyn.cascade`` JSON. A branch that did not end where it should raises
    :class:`SolverError` with the whole document as ``partial``.
    """
    opts = _opts(sets)
    if isinstance(depth, bool) or not isinstance(depth, (int, np.integer)):
        raise ValueError(f"depth: {depth!r} is not an integer")
    doc = json.loads(
        _native.cascade(
            _case_arg(case), _sets(sets), opts, from_, to, str(param), int(period), int(depth)
        )
    )
    name = doc["param"]
    for br in doc["branches"]:
        _branch_arrays(br, name)
    for br in doc["branches"]:
        reason = _stop_reason(br)
        back = br.get("backward_status")
        if reason is None and back is not None and _stop_reason(back) is not None:
            reason = f"backward leg: {_stop_reason(back)}"
        if reason is not None:
            _fail(doc, f"cascade: branch {br['index']}: {reason}")
    return doc


def jumps(case, from_=None, to=None, **sets):
    """The jumps of the W range (the figure's by default): each fold of the branch with
    a stable side, where a slow sweep jumps, and the attractor it lands on.

    Returns a list of dicts (``kind`` ``up_sweep``/``down_sweep``, ``omega``,
    ``p_a_before``, ``p_a_after``, ``omega_after``, ``period_after``, contacts), in
    arclength order of the branch; the same as the CLI's ``geardyn jumps`` JSON.
    Use :func:`table` for a pandas DataFrame.
    """
    opts = _opts(sets)
    doc = json.loads(_native.jumps(_case_arg(case), _sets(sets), opts, from_, to))
    reason = _stop_reason(doc)
    if reason is not None:
        _fail(doc, f"jumps: {reason}")
    order = ("kind", "omega", "p_a_before", "p_a_after", "omega_after", "period_after",
             "contact_before", "contact_after")
    return [dict(sorted(j.items(), key=lambda kv: order.index(kv[0]) if kv[0] in order else len(order)))
            for j in doc["jumps"]]


def _axis(key, value, default_n):
    """An axis ``(name, from, to[, n])`` or ``'NAME:FROM:TO[:N]'`` as ``(name, from, to, n)``."""
    if isinstance(value, str):
        parts = value.split(":")
    elif isinstance(value, (tuple, list)):
        parts = list(value)
    else:
        raise ValueError(f"{key}: expected (name, from, to, n) or 'NAME:FROM:TO:N', got {type(value).__name__}")
    if len(parts) == 3 and default_n is not None:
        parts = parts + [default_n]
    if len(parts) != 4:
        raise ValueError(f"{key} {value!r}: expected (name, from, to, n) or 'NAME:FROM:TO:N', e.g. 'omega:0.1:3:200'")
    name = str(parts[0]).strip()
    try:
        a, b = float(parts[1]), float(parts[2])
    except (TypeError, ValueError):
        raise ValueError(f"{key} {value!r}: FROM and TO must be numbers") from None
    n = parts[3]
    if isinstance(n, str):
        n = n.strip()
        if not n.isdigit():
            raise ValueError(f"{key} {value!r}: N must be a whole number")
        n = int(n)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"{key} {value!r}: N must be a whole number")
    return (name, a, b, int(n))


def floquet_map(case, x=("omega", 0.1, 3.0, 200), y=("eps", 0.0, 1.0, 200), boundaries=True, **sets):
    """Floquet stability map of the case's linear time-varying system (every clearance
    in drive contact) on a grid of two parameters: the CLI's ``geardyn floquet-map``.

    ``x`` and ``y`` are axes ``(name, from, to, n)`` or ``'NAME:FROM:TO:N'`` (any
    parameter name of ``--set``; default W (``omega``) 0.1..3 and eps 0..1, 200 points
    each). Returns a dict: ``x``, ``y`` (numpy arrays of the axis values), ``x_param``,
    ``y_param``, ``max_abs_mu`` (numpy array ``[len(y), len(x)]``: the spectral radius of
    the monodromy over one mesh period, the largest ``|mu|``), ``stable`` (bool array:
    ``max_abs_mu < 1``, asymptotically stable; an undamped system has ``|mu| = 1`` to
    rounding where it is stable, so threshold ``max_abs_mu`` yourself there),
    ``boundaries`` (the traced tongue boundaries: dicts with ``tongue``, ``kind``,
    ``points`` as an ``[n, 2]`` array), ``natural_frequencies``, ``undamped`` and
    ``stats``.
    """
    xa, ya = _axis("x", x, None), _axis("y", y, None)
    doc = json.loads(_native.floquet_map(_case_arg(case), _sets(sets), xa, ya, bool(boundaries)))
    xs = np.asarray(doc.pop(doc["x_param"]), dtype=float)
    ys = np.asarray(doc.pop(doc["y_param"]), dtype=float)
    radius = np.asarray(doc.pop("spectral_radius"), dtype=float).reshape(len(ys), len(xs))
    doc["x"], doc["y"] = xs, ys
    doc["max_abs_mu"] = radius
    doc["stable"] = radius < 1.0
    doc["natural_frequencies"] = np.asarray(doc["natural_frequencies"], dtype=float)
    for b in doc["boundaries"]:
        b["points"] = np.asarray(b["points"], dtype=float).reshape(-1, 2)
    return doc


def _axis_values(a):
    """The values of an axis ``(name, from, to, n)`` exactly as the engine's grid has them."""
    _, lo, hi, n = a
    return np.array([hi if i == n - 1 else lo + (hi - lo) * i / (n - 1) for i in range(n)])


def basins(case, x, y, omega=None, **sets):
    """Basins of attraction at one W: the CLI's ``geardyn basins``.

    ``x`` and ``y`` are axes of initial states ``(name, from, to, n)`` or
    ``'NAME:FROM:TO:N'`` over two coordinates of the physical state ``[q; q']``: ``p``,
    ``dp`` (3-DOF: ``y1``, ``y2``, ``p``, ``dy1``, ``dy2``, ``dp``); the other coordinates
    start at their static values. ``omega`` (or ``omega=`` among ``sets``) is the
    dimensionless mesh frequency W. Every grid point is marched to its attractor and
    classified as ``sweep`` does; points on the same attractor (same period and contact,
    section states equal up to a cyclic shift within ``options['same_tol']``) are grouped.

    Returns a dict: ``x``, ``y`` (numpy arrays of the axis values), ``grid`` (int array
    ``[len(y), len(x)]``: the index in ``attractors`` of each starting point),
    ``fractions`` (numpy array, one per attractor), ``attractors`` (dicts with ``status``,
    ``period``, ``contact``, ``p_a``, ``state``, ``orbit``, ``confirmed``,
    ``multipliers`` as complex numbers, ``count``, ``fraction``), and ``doc`` (the whole
    document).
    """
    if omega is not None:
        sets["omega"] = omega
    opts = _opts(sets)
    xa, ya = _axis("x", x, None), _axis("y", y, None)
    doc = json.loads(_native.basins(_case_arg(case), _sets(sets), opts, xa, ya))
    attractors = []
    for a in doc["attractors"]:
        a = dict(a)
        if a.get("multipliers") is not None:
            a["multipliers"] = np.array([complex(re, im) for re, im in a["multipliers"]])
        a["state"] = np.asarray(a["state"], dtype=float)
        a["orbit"] = np.asarray(a["orbit"], dtype=float)
        attractors.append(a)
    return {
        "x": _axis_values(xa),
        "y": _axis_values(ya),
        "grid": np.asarray(doc["grid"], dtype=int),
        "fractions": np.array([a["fraction"] for a in attractors]),
        "attractors": attractors,
        "doc": doc,
    }


_GRID_N = 46, 26  # the CLI's --grid default


def _chart_frames(doc):
    import pandas as pd

    xn, yn = doc["x"]["name"], doc["y"]["name"]
    cells, found = [], []
    for row in doc["rows"]:
        for i, c in enumerate(row["cells"]):
            rec = {"i": i, "j": row["j"], xn: c["x"], yn: row["y"], "contact": c["contact"],
                   "multi_valued": c["multi_valued"], "periodicity": c["periodicity"]["kind"],
                   "period": c["periodicity"].get("period")}
            for side in ("up", "down"):
                for k, v in c[side].items():
                    rec[f"{side}_{k}"] = v
            rec["sweeps_differ"] = c["sweeps_differ"]
            rec["attractors"] = len(c["attractors"])
            cells.append(rec)
            for n, a in enumerate(c["attractors"]):
                found.append({"i": i, "j": row["j"], xn: c["x"], yn: row["y"], "attractor": n,
                              **{k: v for k, v in a.items() if k != "reached_from"},
                              "reached_from": ";".join(a["reached_from"])})
    curves, crossings, sides = [], [], []
    cs = doc.get("curves") or {}
    for n, cv in enumerate(cs.get("curves", [])):
        tag = {"curve": n, "kind": cv["kind"], "period": cv["period"]}
        for k, (px, py) in enumerate(cv["points"]):
            curves.append({**tag, "point": k, xn: px, yn: py})
        for cr in cv.get("crossings", []):
            crossings.append({**tag, xn: cr["x"], yn: cr["y"]})
        sides.append({**tag, "sides": cv.get("sides")})
    codim2 = [dict(p) for p in cs.get("codim2", [])]
    cols = lambda extra: ["curve", "kind", "period"] + extra
    return {
        "cells": pd.DataFrame(cells),
        "attractors": pd.DataFrame(found),
        "curves": pd.DataFrame(curves, columns=cols(["point", xn, yn])),
        "crossings": pd.DataFrame(crossings, columns=cols([xn, yn])),
        "codim2": pd.DataFrame(codim2),
        "curve_sides": sides,
    }


def chart(case, x=("omega", 0.2, 2.0), y=("eps", 0.0, 0.5), grid=_GRID_N, curves=True,
          seeds=None, levels=None, starts=3, basin_starts=0, max_period=4, **sets):
    """Regime chart in two parameters: the CLI's ``geardyn chart``. The response regime
    of every cell of an ``nx`` x ``ny`` grid (each row swept up and down in x), and with
    ``curves`` the curves of special points of the periodic orbits (fold = jump,
    period doubling, Neimark-Sacker, grazing) traced by two-parameter continuation:
    those of the period-1 orbits, and with ``max_period`` (the CLI's ``--max-period``:
    1, 2, 4, 8 or 16, default 4) those of the period-2, 4, ... orbits of the
    period-doubling cascade switched at the seed branches' doublings.

    ``x`` and ``y`` are axes ``(name, from, to)`` (``n`` from ``grid``, default 46 x 26)
    or ``(name, from, to, n)`` / ``'NAME:FROM:TO:N'``. ``seeds``: the y values of the
    one-parameter seed branches (default 5 evenly spaced); ``levels``: more y levels
    where each curve's crossing is located exactly (every seed level and the y range's
    ends are located too); ``starts``: the starting states marched at every cell beyond
    the up and down sweeps (the CLI's ``--starts``: rest, then kicks of the mesh
    velocity; 0 = the sweeps only); ``basin_starts``: the side n of an n x n grid of
    starting states marched at every cell too (the CLI's ``--basin-starts``: the mesh
    displacement and velocity over the window :func:`basins` picks around the sweeps'
    attractors there; 0 = none). Needs pandas. Returns a dict of pandas DataFrames:
    ``cells`` (one row per cell: ``i``, ``j``, the two parameters by name,
    ``contact``, ``multi_valued`` (more than one attractor found), ``periodicity``,
    ``period``, the ``up_*`` / ``down_*`` attractors' ``p_a``, ``p_m``, ``p_max``,
    ``p_min``, ``status``, ``period``, ``contact``, ``sweeps_differ`` and
    ``attractors``, the number found), ``attractors`` (one row per distinct attractor
    of a cell: ``i``, ``j``, the parameters, ``attractor`` index, its measures and
    ``reached_from``, the starts that reached it joined by ``;``), ``curves`` (one row
    per curve point: ``curve``,
    ``kind``, ``period``, ``point``, the two parameters), ``crossings`` (the curves' exact
    crossings of the seed levels, ``levels`` and the range's ends), ``codim2``; and
    ``curve_sides`` (the regimes on each side of each curve), ``document`` (the CLI's
    JSON document as a dict). A failed sweep or curve trace raises :class:`SolverError`.
    """
    try:
        import pandas  # noqa: F401
    except ImportError as e:
        raise ImportError("geardyn.chart needs pandas: pip install pandas") from e
    if isinstance(grid, str):
        grid = grid.split(":")
    if not isinstance(grid, (tuple, list)) or len(grid) != 2:
        raise ValueError(f"grid {grid!r}: expected (nx, ny)")
    xa, ya = _axis("x", x, grid[0]), _axis("y", y, grid[1])
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 0:
        raise ValueError(f"starts {starts!r}: expected a whole number >= 0")
    if isinstance(basin_starts, bool) or not isinstance(basin_starts, int) or basin_starts < 0:
        raise ValueError(f"basin_starts {basin_starts!r}: expected a whole number >= 0")
    if isinstance(max_period, bool) or not isinstance(max_period, int) or max_period < 1:
        raise ValueError(f"max_period {max_period!r}: expected 1, 2, 4, 8 or 16")
    opts = _opts(sets)
    num = lambda key, v: [float(t) for t in (v or [])]
    doc = json.loads(_native.chart(_case_arg(case), _sets(sets), opts, xa, ya, bool(curves),
                                   num("seeds", seeds), num("levels", levels), int(starts),
                                   int(basin_starts), int(max_period)))
    if doc["status"] == "failed":
        _fail(doc, f"chart: {doc['failure']['reason']}")
    out = _chart_frames(doc)
    out["document"] = doc
    return out


def table(rows):
    """A list of records (e.g. :func:`jumps`) or a dict of equal-length arrays (e.g.
    ``sweep(...)['up']``) as a pandas DataFrame; needs pandas installed."""
    try:
        import pandas as pd
    except ImportError as e:  # pandas is optional
        raise ImportError("geardyn.table needs pandas: pip install pandas") from e
    return pd.DataFrame(rows)
