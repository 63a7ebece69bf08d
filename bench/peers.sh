#!/usr/bin/env bash
# The 2D dam break (a = 0.25 m, dx = 0.005 m, to T* = 3) run by pyro-sph and
# by a peer code, salva2d's DFSPH, alternately on this machine: the ratio of
# whole-process wall times and both fronts Z*(T* = 3).
#
# The peer's harness lives outside this repository (../shared/peers/
# salva-dambreak in the development set-up); give its folder as the first
# argument or in PEER_DIR. Without it the script runs pyro-sph alone.
#
#   bench/peers.sh [PEER_DIR] [RUNS]        (default RUNS = 3)
set -euo pipefail
cd "$(dirname "$0")/.."
peer="${1:-${PEER_DIR:-../shared/peers/salva-dambreak}}"
runs="${2:-3}"
out="${TMPDIR:-/tmp}/pyro-peers"
mkdir -p "$out"
cargo build --release -q -p pyro-driver --bin pyro
have_peer=0
if [ -f "$peer/Cargo.toml" ]; then
  CARGO_TARGET_DIR=target/peers cargo build --release -q --manifest-path "$peer/Cargo.toml"
  have_peer=1
else
  echo "no peer harness at $peer: pyro-sph alone" >&2
fi
now() { date +%s.%N; }
pyro_t=(); peer_t=()
for i in $(seq 1 "$runs"); do
  t0=$(now)
  target/release/pyro run scenes/dam_break_2d.toml --out "$out/pyro" --quiet > /dev/null
  t1=$(now); pyro_t+=("$(python3 -c "print($t1 - $t0)")")
  if [ "$have_peer" = 1 ]; then
    t0=$(now)
    target/peers/release/salva-dambreak --dx 0.005 > "$out/salva.csv" 2> "$out/salva.log"
    t1=$(now); peer_t+=("$(python3 -c "print($t1 - $t0)")")
  fi
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
pm=$(median "${pyro_t[@]}")
# Z*(T* = 3): pyro's front column over a = 0.25 m at the last diagnostics row.
pz=$(python3 - "$out/pyro/diagnostics.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(f"{float(rows[-1]['front_x']) / 0.25:.3f}")
PY
)
echo "pyro-sph: median wall $(printf "%.2f" "$pm") s over ${runs} runs, Z*(3) = ${pz}"
if [ "$have_peer" = 1 ]; then
  sm=$(median "${peer_t[@]}")
  sz=$(tail -1 "$out/salva.csv" | awk -F, '{printf "%.3f", $4}')
  echo "salva2d DFSPH: median wall $(printf "%.2f" "$sm") s over ${runs} runs, Z*(3) = ${sz}"
  echo "ratio pyro-sph / salva2d: $(python3 -c "print(f'{$pm / $sm:.2f}')")"
fi
