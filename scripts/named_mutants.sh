#!/usr/bin/env bash
# The four named mutations of docs/testing.md ("Mutations by hand"), each applied to the
# source tree, the physics tests that should catch it run, and the tree restored:
#
#   saltation   the saltation term's sign flipped (flow/src/engine/saltation.rs, += -> -=)
#   magnus4     the Magnus-6 commutator coefficient -1/60 -> -1/30 (flow/src/kernel.rs,
#               both affine kernels): the step is then of order 4
#   stable101   is_stable loosened from |mu| < 1 to |mu| <= 1.01 (flow/src/floquet.rs)
#   bearing     the 3-DOF bearing-clearance offset halved (model/src/system.rs: the
#               contact force offset of the bearing coordinates is s b / 2, not s b)
#
# Usage: scripts/named_mutants.sh [NAME...]   (default: all four)
# Prints one line per test and a summary; exits 0 when every mutation is caught, 1 when
# one is missed, 2 on a usage error, a build error or a mutation that no longer applies. The files are
# restored on exit (also on Ctrl-C). Needs a clean tree for the four files.
# Runs under `nice -n 19` when NICE is unset; CARGO_FLAGS adds cargo options.
set -euo pipefail
cd "$(dirname "$0")/.."

FILES=(crates/flow/src/engine/saltation.rs crates/flow/src/kernel.rs
    crates/flow/src/floquet.rs crates/model/src/system.rs)
NICE=${NICE:-nice -n 19}
# shellcheck disable=SC2206
EXTRA=(${CARGO_FLAGS:-})

for f in "${FILES[@]}"; do
    if ! git diff --quiet -- "$f"; then
        echo "named_mutants: $f has uncommitted changes; commit or stash them first" >&2
        exit 2
    fi
done
restore() { git checkout -q -- "${FILES[@]}"; }
trap restore EXIT

# apply NAME: edit the tree; fail (exit 2) if the expected text is not there
apply() {
    python3 - "$1" <<'EOF'
import sys
name = sys.argv[1]
edits = {
    "saltation": [("crates/flow/src/engine/saltation.rs",
                   "a[(i, bd.pos)] += jump[i] / v;", "a[(i, bd.pos)] -= jump[i] / v;", 1)],
    "magnus4": [("crates/flow/src/kernel.rs", "* (-1.0 / 60.0);", "* (-1.0 / 30.0);", 1),
                ("crates/flow/src/kernel.rs", ".scale(-1.0 / 60.0)", ".scale(-1.0 / 30.0)", 1)],
    "stable101": [("crates/flow/src/floquet.rs",
                   "self.spectral_radius() < 1.0", "self.spectral_radius() <= 1.01", 1)],
    "bearing": [("crates/model/src/system.rs",
                 "offset[c.coord] = s as f64 * c.half_gap;",
                 "offset[c.coord] = s as f64 * c.half_gap"
                 " * if c.coord == self.mesh { 1.0 } else { 0.5 };", 1)],
}
for path, old, new, count in edits[name]:
    text = open(path).read()
    if text.count(old) != count:
        sys.exit(f"named_mutants: {name}: expected {count} x {old!r} in {path}, "
                 f"found {text.count(old)}")
    open(path, "w").write(text.replace(old, new))
EOF
}

# the physics tests of each mutation (in the root integration binary, tests/main.rs)
tests_of() {
    case "$1" in
    saltation) echo "brute_force_rotor::eq12_against_brute_force" \
        "engine_monodromy::time_varying_damping_monodromy" ;;
    magnus4) echo "brute_force_rotor::sixth_order_on_impacting_orbits" \
        "brute_force_rotor::rotor_backlash_against_brute_force" ;;
    stable101) echo "stability_ref::period_doubling_stability_against_brute_force" \
        "stability_ref::fold_stability_against_brute_force" ;;
    bearing) echo "brute_force_rotor::rotor_bearing_clearances_against_brute_force" \
        "brute_force_rotor::rotor_backlash_and_bearing_clearances_against_brute_force" ;;
    *) return 1 ;;
    esac
}

names=("$@")
[ ${#names[@]} -gt 0 ] || names=(saltation magnus4 stable101 bearing)
for n in "${names[@]}"; do
    tests_of "$n" >/dev/null || { echo "named_mutants: unknown mutation $n" >&2; exit 2; }
done

log=$(mktemp -t named_mutants.XXXXXX)
summary=()
missed=0
errors=0
for n in "${names[@]}"; do
    restore
    apply "$n" || exit 2
    echo "== $n: $(git diff --stat -- "${FILES[@]}" | tail -1)"
    caught_by=()
    # shellcheck disable=SC2046
    $NICE cargo test --release "${EXTRA[@]}" --test integration -- --exact $(tests_of "$n") \
        >"$log" 2>&1 || true
    for t in $(tests_of "$n"); do
        if grep -q "^test $t \.\.\. ok" "$log"; then
            echo "   passes: $t"
        elif grep -q "^test $t \.\.\. FAILED" "$log"; then
            why=$(awk -v h="---- $t stdout ----" '$0 == h { on = 1; next }
                on && (/^----/ || /^failures:/) { exit }
                on && NF && !/panicked at/ && !/^note:/ && !/^stack backtrace/ { print }' "$log" |
                head -c 240 | tr '\n' ' ')
            echo "   FAILS:  $t: $why"
            caught_by+=("$t")
        else
            echo "   no result for $t (build or run error):"
            tail -20 "$log"
            errors=1
        fi
    done
    if [ ${#caught_by[@]} -gt 0 ]; then
        summary+=("$n: caught by ${caught_by[*]}")
    else
        summary+=("$n: MISSED")
        missed=1
    fi
done
restore
rm -f "$log"
echo "== summary"
printf '%s\n' "${summary[@]}"
[ $errors -eq 0 ] || exit 2
exit $missed
