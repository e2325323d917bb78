#!/usr/bin/env bash
# Runs a fixed set of geardyn commands on shipped cases and writes their outputs to DIR.
# Two such directories (before and after a change) are compared number by number with
# scripts/same_numbers.py. Usage: scripts/same_numbers.sh BIN DIR
set -euo pipefail
bin=$1; out=$2
mkdir -p "$out"
cd "$(dirname "$0")/.."
run() { local name=$1; shift; "$bin" "$@" --out "$out/$name.json" >/dev/null 2>&1 || echo "exit $? for $name" >&2; }
run simulate   simulate data/paper/fig04.json --set eps=0.2 --set omega=0.9
run simulate11 simulate data/paper/fig11.json --set eps=0.2 --set omega=1.2
run simulate12 simulate data/paper/fig12.json --set omega=0.8
run sweep      sweep data/paper/fig04.json --set eps=0.2 --from 0.2 --to 2.0 --step 0.02 --direction both
run sweep11    sweep data/paper/fig11.json --set eps=0.2 --from 0.3 --to 1.6 --step 0.05 --direction both
run branch     branch data/paper/fig04.json --set eps=0.2 --from 0.2 --to 2.0
run branch09   branch data/paper/fig09.json --set eps=0.2 --from 0.2 --to 2.0
run branch11   branch data/paper/fig11.json --set eps=0.2 --from 0.3 --to 1.6
run jumps      jumps data/paper/fig04.json --all-eps
run jumps06    jumps data/paper/fig06.json --all-eps
run jumps09    jumps data/paper/fig09.json --all-eps
run floquet    floquet-map data/paper/fig03.json --omega 0.1:3:60 --eps 0:1:60
run floquet10  floquet-map data/paper/fig10.json --omega 0.1:3:40 --eps 0:1:40
run chart      chart data/paper/fig04.json --x omega:0.2:2 --y eps:0:0.5 --grid 10:6
run chart1     chart data/paper/fig04.json --x omega:0.2:2 --y eps:0:0.5 --grid 10:6 --shard 1/2
run chart2     chart data/paper/fig04.json --x omega:0.2:2 --y eps:0:0.5 --grid 10:6 --shard 2/2
run merged     merge "$out/chart1.json" "$out/chart2.json"
"$bin" paper 4 --out "$out/paper4" >/dev/null 2>&1 || echo "exit $? for paper 4" >&2
"$bin" paper 11 --out "$out/paper11" >/dev/null 2>&1 || echo "exit $? for paper 11" >&2
echo "wrote $out"
