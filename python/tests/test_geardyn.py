"""geardyn's Python API against independent numbers: closed forms, Liouville's formula
and the CLI's own output."""

import json
import math
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import geardyn

from conftest import REPO


def lti_amplitude(w, zeta, fah):
    # p'' + 2 zeta p' + p = fm + b + fah W^2 cos(W t): the linear oscillator's amplitude
    return fah * w**2 / math.sqrt((1 - w**2) ** 2 + (2 * zeta * w) ** 2)


LINEAR = dict(eps=0.0, fm=1.0, fah=None, zeta=0.05, b=1.0)


def linear_case():
    # heavily loaded, no stiffness variation: the teeth never separate, the system is LTI
    case = geardyn.load_case("fig04", eps=0.0, fm=1.0, zeta=0.05)
    assert case["params"]["mesh"]["fah"] == [0.05]
    return case


def test_case_names_and_embedded_case_equal_the_file():
    names = geardyn.case_names()
    shipped = sorted(
        str(f.relative_to(REPO / "data" / d).with_suffix(""))
        for d in ("paper", "systems")
        for f in (REPO / "data" / d).rglob("*.json")
    )
    assert len(names) == len(shipped) == 18
    assert "fig04" in names and "two-stage" in names and "systems/fig04" in names
    # the short name two folders share is the paper's
    assert geardyn.load_case("fig04")["model"] == "gear_pair"
    assert geardyn.load_case("systems/fig04")["model"] == "gearbox"
    embedded = geardyn.load_case("fig04")
    from_file = geardyn.load_case(str(REPO / "data" / "paper" / "fig04.json"))
    assert embedded == from_file
    assert embedded["params"]["mesh"]["eps"] == 0.2
    assert geardyn.load_case("fig04", eps=0.1)["params"]["mesh"]["eps"] == 0.1


@pytest.mark.parametrize("w", [0.5, 0.8, 1.3])
def test_simulate_linear_amplitude_is_the_closed_form(w):
    case = linear_case()
    r = geardyn.simulate(case, omega=w, periods=3, samples=200)
    expect = lti_amplitude(w, 0.05, 0.05)
    assert r["steady"]["p_a"] == pytest.approx(expect, rel=1e-8)
    assert r["steady"]["p_m"] == pytest.approx(1.0 + 1.0, rel=1e-8)  # fm + b
    p = r["series"]["p"]
    assert isinstance(p, np.ndarray) and p.shape == r["t"].shape
    # the sampled history swings within the orbit's extremes and nearly reaches them
    assert p.max() <= 2.0 + expect * (1 + 1e-9)
    assert 0.5 * (p.max() - p.min()) == pytest.approx(expect, rel=1e-3)
    assert r["natural_frequencies"] == pytest.approx([1.0])


def test_sweep_linear_is_the_closed_form_over_w():
    s = geardyn.sweep(linear_case(), from_=0.5, to=1.5, step=0.1, direction="up")
    up = s["up"]
    assert s["down"] is None
    assert isinstance(up["p_a"], np.ndarray) and up["omega"].shape == (11,)
    expect = np.array([lti_amplitude(w, 0.05, 0.05) for w in up["omega"]])
    np.testing.assert_allclose(up["p_a"], expect, rtol=1e-8)
    np.testing.assert_allclose(up["omega"], np.linspace(0.5, 1.5, 11), atol=1e-12)


def test_sweep_both_directions_meet_at_the_ends():
    s = geardyn.sweep("fig04", from_=0.5, to=1.0, step=0.05, eps=0.2)
    assert s["up"]["omega"][0] == pytest.approx(s["down"]["omega"][-1])
    # far from the resonance the response is single-valued: both sweeps agree there
    assert s["up"]["p_a"][0] == pytest.approx(s["down"]["p_a"][-1], rel=1e-6)


def test_jumps_equal_the_cli_json(cli):
    py = geardyn.jumps("fig04", eps=0.2)
    out = subprocess.run(
        [cli, "jumps", str(REPO / "data" / "paper" / "fig04.json"), "--set", "eps=0.2"],
        check=True, capture_output=True, text=True,
    ).stdout
    assert py == json.loads(out)["jumps"]
    kinds = sorted(j["kind"] for j in py)
    assert kinds == ["down_sweep", "up_sweep"]


def test_branch_multipliers_are_complex_and_obey_liouville():
    br = geardyn.branch("fig04", from_=0.5, to=1.2, eps=0.2)
    pts = br["points"]
    mu = pts["multipliers"]
    assert mu.dtype == np.complex128 and mu.shape == (len(pts["value"]), 2)
    # det of the monodromy = exp(trace integral) = exp(-2 zeta T), T = 2 pi / W
    expect = np.exp(-2 * 0.05 * 2 * np.pi / pts["value"])
    np.testing.assert_allclose(np.prod(mu, axis=1), expect, rtol=1e-7, atol=1e-12)
    # stable means every multiplier inside the unit circle
    np.testing.assert_array_equal(pts["stable"], np.all(np.abs(mu) < 1, axis=1))
    kinds = {sp["kind"] for sp in br["special_points"]}
    assert "fold" in kinds
    for sp in br["special_points"]:
        assert sp["multipliers"].dtype == np.complex128


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: geardyn.load_case("fig04", zeta=-1), "zeta"),
        (lambda: geardyn.load_case("fig04", nosuch=1), "nosuch"),
        (lambda: geardyn.simulate("fig04", omega=-1), "omega"),
        (lambda: geardyn.sweep("fig04", from_=0.5, to=1.0, step=0), "step"),
        (lambda: geardyn.sweep("fig04", direction="sideways"), "direction"),
        (lambda: geardyn.branch("fig04", param="nosuch"), "nosuch"),
        (lambda: geardyn.jumps("fig04", from_=1.0, to=1.0), "from_"),
        (lambda: geardyn.load_case("no/such/case.json"), "no/such/case.json"),
        (lambda: geardyn.load_case("fig04", eps="x"), "eps"),
    ],
)
def test_bad_input_raises_value_error_naming_the_field(call, field):
    with pytest.raises(ValueError) as e:
        call()
    assert field in str(e.value)
    assert not isinstance(e.value, geardyn.SolverError)


@pytest.mark.parametrize("sets", [["zeta=-1"], ["eps=2"], ["nosuch=1"]])
def test_bad_input_message_is_the_cli_message(cli, sets):
    kw = {k: float(v) for k, v in (s.split("=") for s in sets)}
    with pytest.raises(ValueError) as e:
        geardyn.simulate("fig04", **kw)
    args = [cli, "simulate", str(REPO / "data" / "paper" / "fig04.json")]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip() == f"error: {e.value}"


def test_solver_error_is_a_runtime_error_with_the_partial_result():
    assert issubclass(geardyn.SolverError, RuntimeError)
    assert not issubclass(geardyn.SolverError, ValueError)
    # a valid but subnormal mean load with the teeth always in mesh (b = 0): the dynamic
    # factor (max force / F_m) overflows, which the solver reports as a failure (exit 1
    # in the CLI), never as inf in a result
    with pytest.raises(geardyn.SolverError) as e:
        geardyn.sweep("fig04", from_=0.5, to=0.6, step=0.05, direction="up", fm=5e-324, b=0)
    assert "sweep" in str(e.value)
    assert e.value.partial["status"] == "failed"


def test_an_unreachable_tolerance_is_bad_input():
    # below 1e-15 no cell count can meet the propagator tolerance: refused before work
    with pytest.raises(ValueError, match="tol"):
        geardyn.sweep("fig04", from_=0.5, to=0.6, step=0.05, direction="up", tol=1e-300)


def test_computation_releases_the_gil():
    # a Python thread keeps running while Rust computes a branch
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=count)
    t.start()
    before = len(ticks)
    geardyn.branch("fig04", from_=0.5, to=1.2, eps=0.2)
    during = len(ticks) - before
    done.set()
    t.join()
    # with the GIL held the thread could not run at all during the call
    assert during > 0


# --- floquet_map ---------------------------------------------------------------------


def test_floquet_map_undamped_tongue_at_w2_starts_at_eps_0():
    # p'' + (1 - eps cos W t) p = 0 (fig03's system, zeta = 0) is Mathieu's equation
    # x'' + (a - 2 q cos 2 tau) x = 0 with tau = W t / 2, a = 4 / W^2, q = 2 eps / W^2.
    # The principal tongue a = 1 -+ q + O(q^2) touches eps = 0 at W = 2: at eps = 0 every
    # multiplier is on the unit circle, at small eps the centre W = 2 is unstable with the
    # growth exp(sigma T), sigma = eps / 4 + O(eps^2), T = pi.
    m = geardyn.floquet_map("fig03", x=("omega", 1.8, 2.2, 41), y="eps:0:0.1:11", zeta=0.0)
    assert m["x_param"] == "omega" and m["y_param"] == "eps"
    w, eps, r = m["x"], m["y"], m["max_abs_mu"]
    assert r.shape == (11, 41) and m["stable"].dtype == bool and m["undamped"]
    np.testing.assert_allclose(w, np.linspace(1.8, 2.2, 41), atol=1e-12)
    np.testing.assert_allclose(r[0], 1.0, atol=1e-9)  # eps = 0: neutrally stable
    centre = np.argmin(np.abs(w - 2.0))
    for j in range(1, 11):
        e = eps[j]
        assert r[j, centre] > 1.0 + 1e-3, (e, r[j, centre])
        assert math.log(r[j, centre]) / math.pi == pytest.approx(e / 4, rel=0.05)
        # outside the tongue's first-order edges W = 2 / sqrt(1 +- q), q = eps / 2 (with a
        # margin for the O(q^2) terms) the multipliers stay on the circle
        lo, hi = 2 / math.sqrt(1 + e / 2), 2 / math.sqrt(1 - e / 2)
        outside = (w < lo - 0.01) | (w > hi + 0.01)
        np.testing.assert_allclose(r[j, outside], 1.0, atol=1e-8)
        inside = (w > lo + 0.01) & (w < hi - 0.01)
        assert np.all(r[j, inside] > 1.0)
    assert any(b["tongue"] == "2w1/1" for b in m["boundaries"])
    for b in m["boundaries"]:
        assert b["points"].ndim == 2 and b["points"].shape[1] == 2


def test_floquet_map_damping_lifts_the_tongue_to_eps_4_zeta():
    # with damping the exponent at the centre is eps / 4 - zeta: unstable above eps = 4 zeta
    m = geardyn.floquet_map("fig03", x="omega:1.9:2.1:21", y=("eps", 0.0, 0.4, 41), boundaries=False)
    w, eps, st = m["x"], m["y"], m["stable"]
    c = np.argmin(np.abs(w - 2.0))
    zeta = geardyn.load_case("fig03")["params"]["mesh"]["zeta"]
    assert zeta == 0.05
    np.testing.assert_array_equal(st, m["max_abs_mu"] < 1.0)
    assert st[eps < 4 * zeta - 0.02, c].all()
    assert not st[eps > 4 * zeta + 0.02, c].any()
    assert m["boundaries"] == []


def test_floquet_map_equals_the_cli(cli, tmp_path):
    out = tmp_path / "map.json"
    subprocess.run(
        [cli, "floquet-map", str(REPO / "data" / "paper" / "fig03.json"),
         "--x", "omega:0.5:2.5:30", "--y", "eps:0:0.8:20", "--out", str(out)],
        check=True, capture_output=True,
    )
    doc = json.loads(out.read_text())
    m = geardyn.floquet_map("fig03", x="omega:0.5:2.5:30", y="eps:0:0.8:20")
    np.testing.assert_array_equal(m["max_abs_mu"], np.asarray(doc["spectral_radius"]))
    assert len(m["boundaries"]) == len(doc["boundaries"])
    for a, b in zip(m["boundaries"], doc["boundaries"]):
        assert a["tongue"] == b["tongue"]
        np.testing.assert_array_equal(a["points"], np.asarray(b["points"]))


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(x=("omega", 1.0, 0.5, 10)), "omega"),
        (dict(x=("omega", 0.5, 1.0, 1)), "omega"),
        (dict(x=("nosuch", 0.5, 1.0, 10)), "nosuch"),
        (dict(x="omega:0.5:1"), "x"),
        (dict(x=("eps", 0.0, 0.5, 10), y=("eps", 0.0, 0.5, 10)), "eps"),
        (dict(y=("eps", 0.0, 5.0, 10)), "eps"),
        (dict(x=("omega", -1.0, 1.0, 10)), "omega"),
    ],
)
def test_floquet_map_bad_axes_raise_value_error(kw, field):
    with pytest.raises(ValueError) as e:
        geardyn.floquet_map("fig03", **kw)
    assert field in str(e.value)
    assert not isinstance(e.value, geardyn.SolverError)


# --- chart ---------------------------------------------------------------------------


def test_chart_fold_curve_meets_the_jumps_at_the_same_eps():
    # the fold curves of the chart, crossing the level eps = 0.2 (a seed level, located
    # exactly), are the jump frequencies of the one-parameter branch at eps = 0.2
    ch = geardyn.chart("fig04", x=("omega", 0.5, 1.0), y=("eps", 0.0, 0.2), grid=(6, 3))
    folds = ch["crossings"][(ch["crossings"]["kind"] == "fold")]
    at = np.sort(folds[np.isclose(folds["eps"], 0.2, atol=1e-12)]["omega"].to_numpy())
    js = sorted(j["omega"] for j in geardyn.jumps("fig04", from_=0.5, to=1.0, eps=0.2))
    assert len(at) == len(js) == 2
    np.testing.assert_allclose(at, js, atol=1e-8)
    # each fold curve's points are a polyline in the plane, inside the chart's rectangle
    c = ch["curves"]
    assert {"curve", "kind", "point", "omega", "eps"} <= set(c.columns)
    fold_pts = c[c["kind"] == "fold"]
    assert len(fold_pts) > 4
    assert fold_pts["omega"].between(0.5 - 1e-9, 1.0 + 1e-9).all()
    assert fold_pts["eps"].between(-1e-9, 0.2 + 1e-9).all()


def test_chart_period_two_fold_curve_meets_the_cascade_fold_at_its_seed_level():
    # with max_period = 2 the chart traces the curves of the period-2 orbits switched at
    # the seed branch's doubling: the period-2 fold curve crosses its seed level eps =
    # 0.25 at the fold of the cascade's period-2 branch there
    ch = geardyn.chart("fig04", x=("omega", 0.9, 2.0), y=("eps", 0.2, 0.45), grid=(2, 2),
                       starts=0, seeds=[0.25], max_period=2)
    cr = ch["crossings"]
    at = cr[(cr["kind"] == "fold") & (cr["period"] == 2) & np.isclose(cr["eps"], 0.25)]
    c = geardyn.cascade("fig04", depth=2, from_=0.9, to=2.0, eps=0.25)
    folds = [sp["omega"] for b in c["branches"] if b["period"] == 2
             for sp in b["special_points"] if sp["kind"] == "fold"]
    assert len(at) >= 1
    for w in at["omega"]:
        assert min(abs(w - f) for f in folds) < 1e-8
    assert set(ch["curves"]["period"]) == {1, 2}
    with pytest.raises(ValueError) as e:
        geardyn.chart("fig04", x=("omega", 0.9, 2.0), y=("eps", 0.2, 0.45), grid=(2, 2),
                      max_period=3)
    assert "max_period" in str(e.value)


def test_chart_basin_starts_find_the_subharmonic_the_sweeps_miss():
    # at eps = 0, W 1.4 .. 1.7 both sweeps stay on the period-1 orbit; a 3 x 3 grid of
    # basin starts per cell also reaches the period-2 subharmonic, listed with the
    # starts that reached it
    ch = geardyn.chart("fig04", x=("omega", 1.4, 1.7), y=("eps", 0.0, 0.1), grid=(4, 2),
                       curves=False, starts=0, basin_starts=3)
    a = ch["attractors"]
    sub = a[(a["period"] == 2) & (a["eps"] == 0.0)]
    assert len(sub) >= 3
    assert sub["reached_from"].str.startswith("basin ").all()
    assert ch["document"]["options"]["basin_starts"] == 3
    with pytest.raises(ValueError) as e:
        geardyn.chart("fig04", grid=(2, 2), curves=False, basin_starts=9)
    assert "basin_starts 9" in str(e.value)


def test_chart_cells_equal_the_cli_and_are_multi_valued_between_the_jumps(cli, tmp_path):
    out = tmp_path / "chart.json"
    subprocess.run(
        [cli, "chart", str(REPO / "data" / "paper" / "fig04.json"),
         "--x", "omega:0.5:1.0", "--y", "eps:0:0.2", "--grid", "11:3", "--no-curves",
         "--out", str(out)],
        check=True, capture_output=True,
    )
    doc = json.loads(out.read_text())
    ch = geardyn.chart("fig04", x="omega:0.5:1.0:11", y="eps:0:0.2:3", curves=False)
    cells = ch["cells"]
    assert len(cells) == 11 * 3 and ch["curves"].empty
    want = [(c["x"], row["y"], c["contact"], c["up"]["p_a"], c["down"]["p_a"])
            for row in doc["rows"] for c in row["cells"]]
    got = list(cells[["omega", "eps", "contact", "up_p_a", "down_p_a"]].itertuples(index=False, name=None))
    assert got == want
    # at eps = 0.2 the sweeps differ exactly between the two jumps (0.6055 and 0.7562)
    row = cells[cells["j"] == 2]
    between = row["omega"].between(0.61, 0.75)
    assert row[between]["sweeps_differ"].all()
    assert not row[~row["omega"].between(0.6, 0.76)]["sweeps_differ"].any()
    # one row of `attractors` per attractor of a cell, as in the document
    found = ch["attractors"]
    want = [(c["x"], row["y"], a["p_max"], ";".join(a["reached_from"]))
            for row in doc["rows"] for c in row["cells"] for a in c["attractors"]]
    assert list(found[["omega", "eps", "p_max", "reached_from"]].itertuples(index=False, name=None)) == want
    assert (cells["attractors"] == found.groupby(["j", "i"]).size().to_numpy()).all()
    assert (cells["multi_valued"] == (cells["attractors"] > 1)).all()


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(x=("omega", 1.0, 0.5)), "omega"),
        (dict(x=("nosuch", 0.5, 1.0)), "nosuch"),
        (dict(x=("eps", 0.0, 0.2), y=("eps", 0.0, 0.2)), "eps"),
        (dict(grid=(1, 3)), "omega"),
        (dict(zeta=0.0), "zeta"),
        (dict(grid=(2,)), "grid"),
        (dict(starts=-1), "starts"),
        (dict(starts=65), "starts"),
        (dict(starts=1.5), "starts"),
    ],
)
def test_chart_bad_input_raises_value_error(kw, field):
    with pytest.raises(ValueError) as e:
        geardyn.chart("fig04", **kw)
    assert field in str(e.value)
    assert not isinstance(e.value, geardyn.SolverError)


def test_chart_releases_the_gil():
    ticks, done = [], threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=count)
    t.start()
    before = len(ticks)
    geardyn.chart("fig04", x=("omega", 0.5, 1.0), y=("eps", 0.0, 0.2), grid=(6, 3))
    during = len(ticks) - before
    done.set()
    t.join()
    assert during > 0


def test_the_fig04_example_writes_its_png(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "fig04.png"
    r = subprocess.run(
        [sys.executable, str(REPO / "python" / "examples" / "fig04.py"), "--step", "0.1", "--out", str(out)],
        capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"),
    )
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the jumps it prints are the library's
    for j in geardyn.jumps("fig04", eps=0.2):
        assert f"at W = {j['omega']:.6f}" in r.stdout


def test_basins_equals_the_cli_and_finds_the_two_stable_orbits(cli, tmp_path):
    # Fig. 4, eps = 0.2, W = 0.7: inside the jump pair, two stable period-1 orbits (one
    # impacting, one not) share the window; the grouping, fractions and states are the CLI's
    out = tmp_path / "basins.json"
    axes = ["--x", "p:0.37:1.63:7", "--y", "dp:-0.06:0.22:7"]
    subprocess.run(
        [cli, "basins", str(REPO / "data" / "paper" / "fig04.json"), "--set", "eps=0.2",
         "--omega", "0.7", *axes, "--out", str(out)],
        check=True, capture_output=True,
    )
    doc = json.loads(out.read_text())
    b = geardyn.basins("fig04", x="p:0.37:1.63:7", y="dp:-0.06:0.22:7", omega=0.7, eps=0.2)
    np.testing.assert_array_equal(b["grid"], np.asarray(doc["grid"]))
    assert len(b["attractors"]) == len(doc["attractors"]) == 2
    assert sorted(a["contact"] for a in b["attractors"]) == ["no_impact", "single_sided"]
    for a, c in zip(b["attractors"], doc["attractors"]):
        assert a["period"] == 1 and a["confirmed"]
        assert np.all(np.abs(a["multipliers"]) < 1.0)
        np.testing.assert_array_equal(a["state"], np.asarray(c["state"]))
        assert a["fraction"] == c["fraction"]
    assert b["fractions"].sum() == pytest.approx(1.0)
    assert b["grid"].shape == (7, 7) and len(b["x"]) == 7 and b["x"][-1] == 1.63


def test_basins_bad_coordinate_is_a_value_error():
    with pytest.raises(ValueError, match="nosuch"):
        geardyn.basins("fig04", x="nosuch:0:1:5", y="dp:0:1:5", omega=0.7)


# user-defined systems (data/systems/, "model": "gearbox")

SYSTEMS = REPO / "data" / "systems"


def test_the_general_fig04_gives_the_paper_models_jumps():
    # the paper's gear pair written as a gearbox: the same folds to 1e-12
    general = geardyn.jumps(str(SYSTEMS / "fig04.json"), eps=0.2)
    paper = geardyn.jumps("fig04", eps=0.2)
    assert [j["kind"] for j in general] == [j["kind"] for j in paper]
    for g, p in zip(general, paper):
        assert abs(g["omega"] - p["omega"]) < 1e-12
        assert abs(g["p_a_before"] - p["p_a_before"]) < 1e-10


def test_two_stage_jumps_equal_the_cli_and_take_qualified_names(cli):
    path = str(SYSTEMS / "two-stage.json")
    py = geardyn.jumps(path, from_=0.95, to=1.2)
    out = subprocess.run(
        [cli, "jumps", path, "--from", "0.95", "--to", "1.2", "--format", "json"],
        check=True, capture_output=True, text=True,
    ).stdout
    assert py == json.loads(out)["jumps"]
    assert sorted(j["kind"] for j in py) == ["down_sweep", "up_sweep"]
    # stage 1 alone excited: the same pair within the coupling's shift
    alone = geardyn.jumps(path, from_=0.95, to=1.2, **{"mesh2.eps": 0.0, "mesh2.te": 0.0})
    for a, b in zip(py, alone):
        assert a["kind"] == b["kind"] and abs(a["omega"] - b["omega"]) < 2e-3


def test_gearbox_bad_input_is_a_value_error_naming_the_field():
    with pytest.raises(ValueError) as e:
        geardyn.simulate(str(SYSTEMS / "asymmetric.json"), **{"mesh1.coast": -1.0})
    assert "coast" in str(e.value)
    with pytest.raises(ValueError) as e:
        geardyn.simulate(str(SYSTEMS / "two-stage.json"), **{"mesh3.eps": 0.1})
    assert "mesh3" in str(e.value)


def test_cascade_equals_the_cli_and_doubles_its_periods(cli):
    c = geardyn.cascade("fig04", depth=3, eps=0.4)
    out = subprocess.run(
        [cli, "branch", str(REPO / "data" / "paper" / "fig04.json"), "--set", "eps=0.4",
         "--cascade", "3"],
        check=True, capture_output=True, text=True,
    ).stdout
    doc = json.loads(out)
    assert doc["schema"] == {"name": "geardyn.cascade", "version": 1}
    assert [b["period"] for b in c["branches"]] == [b["period"] for b in doc["branches"]]
    assert [b["period"] for b in c["branches"]] == [1, 2, 2, 4]
    zeta = c["params"]["mesh"]["zeta"]
    for br, ref in zip(c["branches"], doc["branches"]):
        pts = br["points"]
        np.testing.assert_array_equal(pts["value"], [p[c["param"]] for p in ref["points"]])
        # Liouville over k forcing periods: det = exp(-2 zeta k T), T = 2 pi / W
        expect = np.exp(-2 * zeta * br["period"] * 2 * np.pi / pts["value"])
        np.testing.assert_allclose(np.prod(pts["multipliers"], axis=1), expect, rtol=1e-7, atol=1e-12)
        if br["parent"] is not None:
            # switched at a period doubling of its parent, which has half its period
            parent = c["branches"][br["parent"]]
            assert br["period"] == 2 * parent["period"]
            assert parent["special_points"][br["parent_special"]]["kind"] == "period_doubling"
    # the period-1 branch's jumps are the ones `jumps` finds
    ones = [{k: v for k, v in j.items() if k not in ("branch", "period")}
            for j in c["jumps"] if j["period"] == 1]
    assert sorted(ones, key=lambda j: j["omega"]) == sorted(
        geardyn.jumps("fig04", eps=0.4), key=lambda j: j["omega"])


@pytest.mark.parametrize("kw", [dict(depth=0), dict(depth=6), dict(depth=5, period=2),
                                dict(depth=2.5)])
def test_cascade_bad_depth_is_a_value_error(kw):
    with pytest.raises(ValueError, match="depth") as e:
        geardyn.cascade("fig04", eps=0.4, **kw)
    assert not isinstance(e.value, geardyn.SolverError)


def test_a_cascade_branch_that_fails_raises_with_the_partial_document():
    # eps = 0.2: the period-2 bubble near W = 2 is affine (teeth in mesh), its leg fails
    with pytest.raises(geardyn.SolverError) as e:
        geardyn.cascade("fig04", depth=3, eps=0.2)
    assert "cascade: branch" in str(e.value)
    assert e.value.partial["schema"]["name"] == "geardyn.cascade"
    assert len(e.value.partial["branches"]) >= 2
