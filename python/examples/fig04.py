"""Fig. 4 of Kahraman & Singh (1991) from Python: p_a over W for the paper's eps values,
swept up and down, and the branch of periodic orbits (stable solid, unstable dashed) at
eps = 0.2 with its jumps.

    pip install ./python matplotlib
    python python/examples/fig04.py [--step 0.01] [--out fig04.png]

Without matplotlib the numbers are printed and the plot is skipped.
"""

import argparse

import numpy as np

import geardyn


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=0.01, help="sweep step in W")
    ap.add_argument("--out", default="fig04.png", help="image file (needs matplotlib)")
    a = ap.parse_args()

    case = geardyn.load_case("fig04")
    fig = case["figure"]
    w0, w1 = fig["omega_range"]
    sweeps = {
        eps: geardyn.sweep(case, from_=w0, to=w1, step=a.step, direction="both", eps=eps)
        for eps in fig["eps_values"]
    }
    br = geardyn.branch(case, eps=0.2)
    jumps = geardyn.jumps(case, eps=0.2)

    for eps, s in sweeps.items():
        gap = np.max(np.abs(s["up"]["p_a"] - s["down"]["p_a"][::-1]))
        print(f"eps = {eps}: {len(s['up']['omega'])} points each way, largest up/down difference of p_a {gap:.4f}")
    print(f"branch at eps = 0.2: {len(br['points']['value'])} points, status {br['status']}")
    for sp in br["special_points"]:
        print(f"  {sp['kind']} at W = {sp['value']:.6f}, p_a = {sp['p_a']:.4f}")
    for j in jumps:
        print(f"  jump ({j['kind']}) at W = {j['omega']:.6f}: p_a {j['p_a_before']:.4f} -> {j['p_a_after']:.4f}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: plot skipped (pip install matplotlib)")
        return

    f, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ax = axes[0]
    for eps, s in sweeps.items():
        (line,) = ax.plot(s["up"]["omega"], s["up"]["p_a"], label=f"eps = {eps} (up)")
        ax.plot(s["down"]["omega"], s["down"]["p_a"], "--", color=line.get_color(), label=f"eps = {eps} (down)")
    ax.set(xlabel="W (dimensionless mesh frequency)", ylabel="p_a", title="Fig. 4: sweeps")
    ax.legend(fontsize=7)
    ax = axes[1]
    pts = br["points"]
    w, pa, stable = pts["value"], pts["p_a"], pts["stable"]
    ax.plot(w, np.where(stable, pa, np.nan), "k-", label="stable")
    ax.plot(w, np.where(stable, np.nan, pa), "k--", label="unstable")
    for j in jumps:
        ax.annotate("", xy=(j["omega_after"], j["p_a_after"]), xytext=(j["omega"], j["p_a_before"]),
                    arrowprops=dict(arrowstyle="->", color="tab:red"))
    ax.set(xlabel="W (dimensionless mesh frequency)", ylabel="p_a", title="branch and jumps, eps = 0.2")
    ax.legend(fontsize=8)
    f.tight_layout()
    f.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
