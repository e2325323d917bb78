"""geardyn's Python API against independent numbers: closed forms, Liouville's formula
and the CLI's own output."""

import json
import math
import subprocess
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
    assert "fig04" in geardyn.case_names() and len(geardyn.case_names()) == 11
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
