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
    "jumps",
    "table",
]


def case_names():
    """Names of the shipped paper cases (``'fig03'`` ... ``'fig14'``)."""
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
    if doc.get("status") == "failed":
        return f"{doc.get('reason')} (last point at {doc.get('last_param')})"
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
    pts = doc.pop("points")
    name = doc["param"]
    cols = _columns(pts, ("p_a", "p_m", "p_max", "p_min", "residual"))
    cols["value"] = np.asarray([p[name] for p in pts], dtype=float)
    cols["stable"] = np.asarray([p["stable"] for p in pts], dtype=bool)
    cols["multipliers"] = np.asarray(_multipliers(pts), dtype=complex).reshape(len(pts), -1)
    doc["points"] = cols
    doc["point_records"] = pts
    specials = []
    for sp in doc["special_points"]:
        flat = dict(sp.get("data", {}), kind=sp["kind"], value=sp[name])
        flat["multipliers"] = np.asarray([complex(re, im) for re, im in flat.get("multipliers", [])], dtype=complex)
        specials.append(flat)
    doc["special_points"] = specials
    reason = _stop_reason(doc)
    if reason is not None:
        _fail(doc, f"branch: {reason}")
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


def table(rows):
    """A list of records (e.g. :func:`jumps`) or a dict of equal-length arrays (e.g.
    ``sweep(...)['up']``) as a pandas DataFrame; needs pandas installed."""
    try:
        import pandas as pd
    except ImportError as e:  # pandas is optional
        raise ImportError("geardyn.table needs pandas: pip install pandas") from e
    return pd.DataFrame(rows)
