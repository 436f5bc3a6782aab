#!/usr/bin/env bash
# Speed of pair sinterdem (Kelvin-Voigt, damping_rate) against gran/hooke on the peers' packings,
# side by side: for each packing and rank count, RUNS alternating runs of each style; prints the
# particle-steps per second of every run and their medians (docs/performance.md).
# usage: SINTERDEM_PEERS=DIR bash lammps/bench.sh [RUNS] [STEPS_10K] [STEPS_100K]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
peers=${SINTERDEM_PEERS:-$here/../../shared/peers}
[ -d "$peers/data" ] || { echo "bench.sh: no packings under $peers/data" >&2; exit 1; }
runs=${1:-5} steps10=${2:-1000} steps100=${3:-100}
bash "$here/build.sh" >/dev/null
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
for tag in 10k 100k; do
  xz -dc "$peers/data/packing_$tag.data.xz" >"$work/$tag.data"
  steps=$steps10; [ "$tag" = 100k ] && steps=$steps100
  for np in 1 2; do
    mpi=""; [ "$np" -gt 1 ] && mpi="mpirun -np $np --bind-to core"
    for r in $(seq "$runs"); do
      for pair in granhooke sinterdem; do
        # The same deck and binary for both: only the pair_style line differs.
        (cd "$here/examples" && $mpi "$here/build/lmp_sinterdem" -in in.packing -var data "$work/$tag.data" \
          -var nsteps "$steps" -var pair "$pair" -log "$work/log" -screen none)
        python3 - "$work/log" "$steps" "$tag" "$np" "$pair" <<'PY'
import re, sys
log = open(sys.argv[1]).read(); n = int(sys.argv[2])
m = re.search(r'Loop time of ([\d.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms', log)
p = re.search(r'^Pair\s*\|\s*\S+\s*\|\s*(\S+)', log, re.M)
print(f"{sys.argv[3]} ranks={sys.argv[4]} {sys.argv[5]} loop_s={float(m.group(1)):.3f} "
      f"pair_s={float(p.group(1)):.3f} particle_steps_per_s={int(m.group(4))*n/float(m.group(1)):.4e}")
PY
      done
    done
  done
done | tee "$work/all.txt"
python3 - "$work/all.txt" <<'PY'
import sys, statistics, collections
d = collections.defaultdict(list)
for l in open(sys.argv[1]):
    f = l.split(); d[(f[0], f[1], f[2])].append(float(f[-1].split('=')[1]))
for (tag, ranks, pair), v in sorted(d.items()):
    print(f"median {tag} {ranks} {pair}: {statistics.median(v):.4e} particle-steps/s over {len(v)} runs")
PY
