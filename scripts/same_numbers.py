#!/usr/bin/env python3
"""Compares two output directories of scripts/same_numbers.sh number by number.

Every JSON file under A must exist under B with the same structure; numbers agree to
TOL (absolute, or relative for |x| > 1), strings and booleans exactly. Keys that hold
timings or versions are skipped. Usage: same_numbers.py A B [--tol 1e-12]
"""
import json, math, pathlib, sys

SKIP = {"notes", "elapsed_s", "wall_s", "seconds", "version_string", "geardyn_version"}


def compare(a, b, path, tol, bad):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in SKIP:
                continue
            if k not in a or k not in b:
                bad.append(f"{path}.{k}: only in {'B' if k not in a else 'A'}")
                continue
            compare(a[k], b[k], f"{path}.{k}", tol, bad)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            bad.append(f"{path}: length {len(a)} vs {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            compare(x, y, f"{path}[{i}]", tol, bad)
    elif isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        if a != b:
            bad.append(f"{path}: {a!r} vs {b!r}")
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if math.isnan(a) and math.isnan(b):
            return
        if abs(a - b) > tol * max(1.0, abs(a), abs(b)):
            bad.append(f"{path}: {a!r} vs {b!r} (diff {abs(a - b):.3e})")
    elif a != b:
        bad.append(f"{path}: {a!r} vs {b!r}")


def main():
    args = sys.argv[1:]
    tol = 1e-12
    if "--tol" in args:
        i = args.index("--tol")
        tol = float(args[i + 1])
        del args[i : i + 2]
    a_dir, b_dir = map(pathlib.Path, args)
    files = sorted(p.relative_to(a_dir) for p in a_dir.rglob("*.json"))
    total_bad = 0
    for rel in files:
        bad = []
        if not (b_dir / rel).exists():
            bad.append("missing in B")
        else:
            compare(json.loads((a_dir / rel).read_text()), json.loads((b_dir / rel).read_text()), "", tol, bad)
        status = "same" if not bad else f"{len(bad)} differences"
        print(f"{rel}: {status}")
        for line in bad[:10]:
            print(f"    {line}")
        total_bad += len(bad)
    print(f"{len(files)} files, {total_bad} differences (tol {tol:g})")
    sys.exit(1 if total_bad else 0)


if __name__ == "__main__":
    main()
