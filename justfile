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

# geardyn against scipy solve_ivp (DOP853) on the same fixed-period sweep.
bench-peer:
    python3 -m pip install --quiet numpy scipy
    cargo build --release
    python3 scripts/peer_bench.py

ci:
    bash .ci/run
