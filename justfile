# Convenience recipes; every command also works without `just`.
set shell := ["bash", "-euo", "pipefail", "-c"]

default: check

lint:
    cargo fmt --all --check
    cargo clippy --workspace --all-targets -- -D warnings

test:
    cargo test --workspace --release

check: lint test

# The main job on a shipped case: exact jump frequencies of Fig. 4 at eps = 0.2.
jumps:
    cargo run --release -- jumps data/paper/fig04.json --set eps=0.2

sweep:
    cargo run --release -- sweep data/paper/fig04.json --set eps=0.2 --from 0.2 --to 2.0 --step 0.01 --direction both --out out/fig04-sweep.json

bench:
    cargo bench --workspace -- --warm-up-time 1 --measurement-time 3

# geardyn's fixed_sweep against a compiled peer (numba DOP853 with exact events) on the
# same fixed-period sweep (Fig. 4, eps = 0.2, up + down, 301 periods per point), in one
# run; prints the ratio, the accuracy of both against a tight reference, and `uptime`.
# The venv under /tmp keeps numba out of the system Python.
bench-peer venv="/tmp/geardyn-peer-venv":
    test -x {{venv}}/bin/python || python3 -m venv {{venv}}
    {{venv}}/bin/python -m pip install --quiet numpy scipy numba
    {{venv}}/bin/python scripts/peer_numba.py
    uptime

# geardyn against scipy solve_ivp (DOP853) on the same fixed-period sweep (slow: a subset).
bench-peer-scipy venv="/tmp/geardyn-peer-venv":
    test -x {{venv}}/bin/python || python3 -m venv {{venv}}
    {{venv}}/bin/python -m pip install --quiet numpy scipy
    {{venv}}/bin/python scripts/peer_bench.py

# Mutation testing (cargo-mutants from crates.io) over the four generic and model crates,
# each mutant tested by its own crate's tests; settings in .cargo/mutants.toml (the
# incremental release profile `mutants`, unviable nalgebra replacements left out). The
# full run is 6,412 mutants (about a day on 2 cores); docs/testing.md gives the sample
# commands, e.g. `just mutants --shard 7/40 --sharding round-robin --in-place --baseline skip`.
mutants *ARGS:
    cargo install --locked cargo-mutants
    cargo mutants -p geardyn-flow -p geardyn-cont -p geardyn-model -p geardyn-stability --output target/mutants {{ARGS}}

# The four named mutations of docs/testing.md (saltation sign, Magnus order 6 -> 4,
# is_stable loosened, bearing offset halved), each against its physics tests; the tree is
# restored after. Pass names to run some: `just named-mutants bearing`.
named-mutants *NAMES:
    bash scripts/named_mutants.sh {{NAMES}}

ci:
    bash .ci/run
