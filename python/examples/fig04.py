# %% [markdown]
# # Fig. 4 of Kahraman & Singh (1991) from Python
#
# The lightly loaded gear pair with backlash, eq. (5): p_a over W (the dimensionless
# mesh frequency) for the paper's eps values, swept up and down as the paper does, and
# at eps = 0.2 the branch of periodic orbits (stable solid, unstable dashed) with its
# special points and the two jumps.
#
#     pip install ./python matplotlib
#     python python/examples/fig04.py [--step 0.01] [--out fig04.png]
#
# Runs headless (matplotlib's Agg backend) and writes a PNG. The cells (`# %%`) run one
# by one in Jupyter or VS Code too. Without matplotlib the numbers are printed and the
# plot is skipped.

# %%
import argparse
import sys

import numpy as np

import geardyn


def parse(argv):
    ap = argparse.ArgumentParser(description="Fig. 4 of Kahraman & Singh (1991) with matplotlib")
    ap.add_argument("--step", type=float, default=0.01, help="sweep step in W")
    ap.add_argument("--out", default="fig04.png", help="image file (needs matplotlib)")
    # in a notebook the kernel's own arguments are not ours
    return ap.parse_known_args(argv)[0]


args = parse(sys.argv[1:])

# %% [markdown]
# ## The case and the sweeps
#
# `load_case` gives the shipped case as a dict; `sweep` marches each W from the
# previous steady state, upward and downward (numpy arrays per direction).

# %%
case = geardyn.load_case("fig04")
fig = case["figure"]
w0, w1 = fig["omega_range"]
sweeps = {
    eps: geardyn.sweep(case, from_=w0, to=w1, step=args.step, direction="both", eps=eps)
    for eps in fig["eps_values"]
}
for eps, s in sweeps.items():
    gap = np.max(np.abs(s["up"]["p_a"] - s["down"]["p_a"][::-1]))
    print(f"eps = {eps}: {len(s['up']['omega'])} points each way, largest up/down difference of p_a {gap:.4f}")

# %% [markdown]
# ## The branch and the jumps at eps = 0.2
#
# `branch` continues the periodic orbits in W (Floquet multipliers as complex arrays);
# `jumps` gives the folds where a slow sweep jumps, and where it lands.

# %%
br = geardyn.branch(case, eps=0.2)
jumps = geardyn.jumps(case, eps=0.2)
print(f"branch at eps = 0.2: {len(br['points']['value'])} points, status {br['status']}")
for sp in br["special_points"]:
    print(f"  {sp['kind']} at W = {sp['value']:.6f}, p_a = {sp['p_a']:.4f}")
for j in jumps:
    print(f"  jump ({j['kind']}) at W = {j['omega']:.6f}: p_a {j['p_a_before']:.4f} -> {j['p_a_after']:.4f}")

# %% [markdown]
# ## The picture

# %%
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
    print("matplotlib is not installed: plot skipped (pip install matplotlib)")

SHORT = {"fold": "fold", "period_doubling": "PD", "neimark_sacker": "NS", "grazing": "grazing"}

if plt is not None:
    f, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    ax = axes[0]
    for eps, s in sweeps.items():
        (line,) = ax.plot(s["up"]["omega"], s["up"]["p_a"], ".", ms=3, label=f"eps = {eps}, up")
        ax.plot(s["down"]["omega"], s["down"]["p_a"], "o", mfc="none", ms=4, color=line.get_color(),
                label=f"eps = {eps}, down")
    ax.set(xlabel="W (dimensionless mesh frequency)", ylabel="p_a (alternating mesh displacement)",
           title="Fig. 4: sweeps up (dots) and down (circles)")
    ax.legend(fontsize=7, ncol=2)

    ax = axes[1]
    pts = br["points"]
    w, pa, stable = pts["value"], pts["p_a"], pts["stable"]
    ax.plot(w, np.where(stable, pa, np.nan), "k-", label="stable")
    ax.plot(w, np.where(stable, np.nan, pa), "k--", lw=1, label="unstable")
    for sp in br["special_points"]:
        ax.plot(sp["value"], sp["p_a"], "x", color="tab:blue")
        ax.annotate(SHORT.get(sp["kind"], sp["kind"]), (sp["value"], sp["p_a"]), fontsize=7,
                    xytext=(4, 4), textcoords="offset points")
    for j in jumps:
        ax.annotate("", xy=(j["omega"], j["p_a_after"]), xytext=(j["omega"], j["p_a_before"]),
                    arrowprops=dict(arrowstyle="->", color="tab:red"))
    s = sweeps[0.2]
    ax.plot(s["up"]["omega"], s["up"]["p_a"], ".", ms=2, color="0.6", label="sweeps, eps = 0.2")
    ax.plot(s["down"]["omega"], s["down"]["p_a"], ".", ms=2, color="0.6")
    ax.set(xlabel="W (dimensionless mesh frequency)", ylabel="p_a",
           title="eps = 0.2: branch, special points, jumps (red)")
    ax.legend(fontsize=8)
    f.tight_layout()
    f.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
