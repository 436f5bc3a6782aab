#!/usr/bin/env bash
# The packing benchmark side by side with LAMMPS gran/hooke (docs/performance.md): for each
# size, RUNS rounds alternating `sinterdem packing` (1 and 2 threads) and LAMMPS (1 and 2
# ranks) on the same packing, then one line per code, size and thread/rank count with the
# median particle-steps per second, the end state (kinetic energy, mean contacts) and the
# peak resident set (/usr/bin/time, of the first round). Each run's line also gives its
# involuntary context switches (`ivcs`): a two-thread run that another process preempted
# waits at every pass for its other thread, so a run with many of them was disturbed.
#
# usage: SINTERDEM_PEERS=DIR bash benches/packing_vs_lammps.sh SINTERDEM_BIN RUNS SIZE...
#   SINTERDEM_BIN may list several binaries separated by commas (say a copy of the binary
#   before a change and the one after): each round then runs each of them in turn before
#   LAMMPS, and their lines are labelled sinterdem@NAME (NAME the file name).
#   SIZE is TAG:STEPS[:NX:NY:NZ], TAG 10k or 100k (the peers' packings), NX NY NZ the
#   replication (`--replicate` here, LAMMPS's `replicate` there), e.g. 100k:100:2:2:2.
# SINTERDEM_BIND sets mpirun's --bind-to (core by default; none on a machine shared with other jobs).
set -euo pipefail
peers=${SINTERDEM_PEERS:-$(cd "$(dirname "$0")/../.." && pwd)/shared/peers}
bin=$1 runs=$2; shift 2
command -v lmp >/dev/null || { echo "lmp not found (apt-get install lammps)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
lammps_line() { # log steps ranks rss
  python3 - "$@" <<'PY'
import re, sys
log = open(sys.argv[1]).read(); n = int(sys.argv[2])
m = re.search(r'Loop time of ([\d.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms', log)
th = re.findall(r'^\s+(\d+)\s+(\S+)\s+(\S+)\s*$', log, re.M)
loop, N = float(m.group(1)), int(m.group(4))
print(f"lammps N={N} steps={n} threads={sys.argv[3]} loop_s={loop:.3f} particle_steps_per_s={N*n/loop:.4e} "
      f"ke_end={float(th[-1][1]):.8e} contacts_per_particle_end={float(th[-1][2]):.4f} maxrss_kB={sys.argv[4]}")
PY
}
for size in "$@"; do
  IFS=: read -r tag steps nx ny nz <<<"$size"
  nx=${nx:-1} ny=${ny:-1} nz=${nz:-1}
  [ -f "$work/$tag.data" ] || xz -dc "$peers/data/packing_$tag.data.xz" >"$work/$tag.data"
  deck="$work/in.packing.$nx.$ny.$nz"
  if [ "$nx$ny$nz" = 111 ]; then cp "$peers/lammps/in.packing" "$deck"; rep=(); else
    sed "/^read_data/a replicate       $nx $ny $nz" "$peers/lammps/in.packing" >"$deck"; rep=(--replicate "$nx" "$ny" "$nz"); fi
  for r in $(seq "$runs"); do
    for t in 1 2; do
      IFS=, read -r -a bins <<<"$bin"
      for b in "${bins[@]}"; do
        /usr/bin/time -o "$work/rss" -f '%M ivcs=%c' "$b" packing --data "$work/$tag.data" --steps "$steps" --threads "$t" \
          "${rep[@]}" >"$work/line"
        line=$(cat "$work/line")
        [ "${#bins[@]}" -gt 1 ] && line="sinterdem@$(basename "$b")${line#sinterdem}"
        echo "$line maxrss_kB=$(cat "$work/rss")"
      done
      mpi=(); [ "$t" -gt 1 ] && mpi=(mpirun -np "$t" --bind-to "${SINTERDEM_BIND:-core}")
      (cd "$work" && /usr/bin/time -o "$work/rss" -f '%M ivcs=%c' "${mpi[@]}" lmp -in "$deck" -var data "$tag.data" \
        -var nsteps "$steps" -log log.lammps -screen none)
      lammps_line "$work/log.lammps" "$steps" "$t" "$(cat "$work/rss")"
    done
  done
done | tee "$work/all"
echo "# medians"
python3 - "$work/all" <<'PY'
import sys, statistics, collections, re
d = collections.defaultdict(list); last = {}; ivcs = collections.defaultdict(list)
for l in open(sys.argv[1]):
    f = dict(kv.split('=', 1) for kv in l.split()[1:])
    key = (l.split()[0], int(f['N']), f['threads'])
    d[key].append(float(f['particle_steps_per_s'])); last.setdefault(key, f)
    ivcs[key].append(int(f.get('ivcs', 0)))
for key in sorted(d, key=lambda k: (k[1], k[2], k[0])):
    f = last[key]
    print(f"{key[0]} N={key[1]} threads/ranks={key[2]} median_particle_steps_per_s={statistics.median(d[key]):.4e} "
          f"runs={len(d[key])} ke_end={f['ke_end']} z={f['contacts_per_particle_end']} maxrss_kB={f['maxrss_kB']} "
          f"ivcs_median={statistics.median(ivcs[key]):.0f}")
PY
