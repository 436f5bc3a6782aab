#!/usr/bin/env bash
# Verifies the LAMMPS pair style `sinterdem` (docs/lammps.md, "Verification"):
#  (a) in.packing with the Kelvin-Voigt law against gran/hooke (the peers' run_lammps_packing.sh):
#      final kinetic energy and mean contact count within 1e-8 relative, on 1 and on 2 ranks;
#  (b) two spheres sintering in LAMMPS (dynamic, mass-scaled) against the exact neck growth
#      (pair::exact::ExactNeck, printed by `cargo run --example lammps_reference -- neck`)
#      within 1e-3;
#  (c) a packing sintered by LAMMPS on 2 ranks and by the bundled solver from the same data
#      file: the relative-density curves agree (tolerance and reasoning at that step);
#  (d) bad law files and bad pair_style arguments stop LAMMPS with an ERROR: line naming the
#      key, the value and the range, never a crash;
#  and a restart: write_restart, read_restart, the same trajectory.
# It builds what it needs (bash lammps/build.sh). Peers (packings, gran/hooke deck): $SINTERDEM_PEERS,
# or ../shared/peers beside the repository.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
peers=${SINTERDEM_PEERS:-$here/../../shared/peers}
if [ ! -x "$peers/run_lammps_packing.sh" ]; then
  echo "lammps/test.sh: the peer references are missing: expected $peers/run_lammps_packing.sh" \
    "(set SINTERDEM_PEERS to the directory that holds it)" >&2
  exit 1
fi
peers=$(cd "$peers" && pwd)

bash "$here/build.sh"
lmp_sd=$here/build/lmp_sinterdem
examples=$here/examples
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpi() { # mpi RANKS CMD...: CMD on RANKS ranks (plain on 1)
  local np=$1; shift
  if [ "$np" -gt 1 ]; then mpirun -np "$np" --oversubscribe "$@"; else "$@"; fi
}
fail=0
ok() { echo "lammps/test.sh: ok: $*"; }
bad() { echo "lammps/test.sh: FAILED: $*" >&2; fail=1; }

# ---------------------------------------------------------------------------------------------
# (a) in.packing: pair sinterdem (Kelvin-Voigt, damping_rate) against gran/hooke.
steps_a=${SINTERDEM_TEST_PACKING_STEPS:-1000}
xz -dc "$peers/data/packing_10k.data.xz" >"$work/packing_10k.data"
summary() { # summary LOG NSTEPS: the fields run_lammps_packing.sh prints, from a log
  python3 - "$1" "$2" <<'PY'
import re, sys
log = open(sys.argv[1]).read(); n = int(sys.argv[2])
m = re.search(r'Loop time of ([\d.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms', log)
th = re.findall(r'^\s+(\d+)\s+(\S+)\s+(\S+)\s*$', log, re.M)
print(f"ke_end={float(th[-1][1]):.8e} contacts_per_particle_end={float(th[-1][2]):.4f}")
PY
}
field() { sed -n "s/.*$1=\([^ ]*\).*/\1/p" <<<"$2"; }
for np in 1 2; do
  ref=$(bash "$peers/run_lammps_packing.sh" 10k "$steps_a" "$np")
  (cd "$examples" && mpi "$np" "$lmp_sd" -in in.packing -var data "$work/packing_10k.data" \
    -var nsteps "$steps_a" -log "$work/packing_$np.log" -screen none)
  ours=$(summary "$work/packing_$np.log" "$steps_a")
  if python3 - "$(field ke_end "$ref")" "$(field ke_end "$ours")" \
    "$(field contacts_per_particle_end "$ref")" "$(field contacts_per_particle_end "$ours")" <<'PY'
import sys
ke_ref, ke, z_ref, z = map(float, sys.argv[1:])
dke, dz = abs(ke / ke_ref - 1), abs(z / z_ref - 1)
print(f"  kinetic energy {ke:.8e} vs gran/hooke {ke_ref:.8e} (rel {dke:.1e}); "
      f"contacts per particle {z:.4f} vs {z_ref:.4f} (rel {dz:.1e})")
sys.exit(0 if dke <= 1e-8 and dz <= 1e-8 else 1)
PY
  then ok "(a) in.packing, $np rank(s), $steps_a steps: pair sinterdem = gran/hooke within 1e-8"
  else bad "(a) in.packing, $np rank(s): pair sinterdem differs from gran/hooke"; fi
done

# ---------------------------------------------------------------------------------------------
# (b) Two spheres sintering: LAMMPS (dynamic, mass-scaled; in.sinter_pair) against the exact
# neck growth from the same start (a0 = 0.2 R_s at t = 0), over a/R_s in [0.35, 0.9 a_eq/R_s]:
# before that window the start from rest (the masses take up the creep rate) dominates.
(cd "$root" && cargo build --release -q --example lammps_reference)
reference=${CARGO_TARGET_DIR:-$root/target}/release/examples/lammps_reference
for run in "1 on" "2 off"; do
  read -r np newton <<<"$run"
  out=$work/sinter_pair_$np.txt
  (cd "$examples" && mpi "$np" "$lmp_sd" -in in.sinter_pair -var out "$out" -log none \
    -screen none -var newton "$newton")
  grep -v '^#' "$out" | awk '{print $2}' |
    (cd "$examples" && "$reference" neck sinter_pair.toml 1e-5 2e-6 0) >"$work/exact.txt"
  if python3 - "$out" "$work/exact.txt" <<'PY'
import sys
sim = [list(map(float, l.split())) for l in open(sys.argv[1]) if not l.startswith('#')]
lines = open(sys.argv[2]).read().split('\n')
a_eq, r_s, _ = map(float, lines[0].split())
exact = [list(map(float, l.split())) for l in lines[1:] if l]
worst, at, n = 0.0, 0.0, 0
for (step, t, a, u, f), (t2, a_ref) in zip(sim, exact):
    if 0.35 * r_s <= a_ref <= 0.9 * a_eq:
        n += 1
        e = abs(a / a_ref - 1)
        if e > worst:
            worst, at = e, a_ref / r_s
print(f"  max |a/a_exact - 1| = {worst:.2e} at a/R_s = {at:.3f} over {n} samples")
sys.exit(0 if n > 1000 and worst <= 1e-3 else 1)
PY
  then ok "(b) two spheres sintering, $np rank(s), newton $newton: within 1e-3 of the exact neck"
  else bad "(b) two spheres sintering, $np rank(s), newton $newton: off the exact neck"; fi
done

# Restart: half the run, write_restart, read_restart (no law file, no pair_style), the other half:
# the same end as the run in one piece, on 2 ranks (the contact crosses them).
(cd "$examples" && mpi 2 "$lmp_sd" -in in.sinter_pair -var nsteps 2000 -var out "$work/whole.txt" \
  -log none -screen none &&
  mpi 2 "$lmp_sd" -in "$here/tests/in.restart_write" -var nsteps 1000 -var out "$work/first.txt" \
    -var restart "$work/half.restart" -log none -screen none &&
  mpi 2 "$lmp_sd" -in "$here/tests/in.restart_read" -var nsteps 1000 -var out "$work/second.txt" \
    -var restart "$work/half.restart" -log none -screen none)
if [ "$(tail -n1 "$work/whole.txt")" = "$(tail -n1 "$work/second.txt")" ]; then
  ok "restart: $(tail -n1 "$work/second.txt" | cut -d' ' -f1-3) as in one run"
else
  bad "restart: $(tail -n1 "$work/second.txt") differs from $(tail -n1 "$work/whole.txt")"
fi

# ---------------------------------------------------------------------------------------------
# (c) The 10k packing sintering freely (sinter_packing.toml, box at 0 Pa) in LAMMPS on 2 ranks
# (fix press/berendsen, modulus 1e7 Pa, Pdamp 1/3000 s) and in the bundled solver (box servo,
# gain 1e-4 1/(Pa s) = 1/(3 modulus Pdamp)), same data file, same step. Tolerance: at every row
# the two relative densities differ by at most 1 % of the densification so far. Both are the
# same model integrated by velocity Verlet; what differs is first order in dt: Berendsen reads
# the pressure of the step it rescales after, the servo that of the step before; Berendsen
# rescales by (1 - e dt)^(1/3) about the centre, the servo by 1 + e dt about a corner; the
# rate of a lasting contact is the change of its overlap in LAMMPS, the velocity plus the
# affine term in the solver. Measured: 0.22 % of the densification at most (at 250 steps,
# where the start transient is), 0.07 % at 2000 steps; a law that missed the box's affine
# motion or a controller off by a factor 2 is off by tens of percent.
steps_c=${SINTERDEM_TEST_SINTER_STEPS:-2000}
(cd "$examples" && mpi 2 "$lmp_sd" -in in.sinter_packing -var data "$work/packing_10k.data" \
  -var nsteps "$steps_c" -var every 250 -var out "$work/density_lammps.txt" -log none -screen none)
(cd "$examples" && "$reference" packing sinter_packing.toml "$work/packing_10k.data" 1e-6 \
  "$steps_c" 250 1e-4 >"$work/density_solver.txt")
if python3 - "$work/density_lammps.txt" "$work/density_solver.txt" <<'PY'
import sys
read = lambda p: {int(l.split()[0]): float(l.split()[2]) for l in open(p) if not l.startswith('#')}
lmp, sol = read(sys.argv[1]), read(sys.argv[2])
rho0 = sol[0]
rows = [s for s in sorted(sol) if s > 0 and s in lmp]
worst = max(abs(lmp[s] - sol[s]) / (sol[s] - rho0) for s in rows)
end = rows[-1]
print(f"  relative density {rho0:.6f} -> LAMMPS {lmp[end]:.8f}, solver {sol[end]:.8f} at step "
      f"{end}; largest difference {worst * 100:.3f} % of the densification over {len(rows)} rows")
sys.exit(0 if len(rows) >= 4 and sol[end] - rho0 > 1e-3 and worst <= 0.01 else 1)
PY
then ok "(c) packing sintering: LAMMPS (2 ranks) and the bundled solver agree within 1 % of the densification"
else bad "(c) packing sintering: LAMMPS and the bundled solver disagree"; fi

# ---------------------------------------------------------------------------------------------
# (d) Bad law files and bad pair_style arguments: an ERROR: line naming key, value and range,
# an orderly exit (status 1, not a signal).
cat >"$work/negative_stiffness.toml" <<'EOF'
[law]
kind = "kelvin-voigt"
[law.kelvin_voigt]
stiffness = -1.0
EOF
cat >"$work/unknown_key.toml" <<'EOF'
[law]
kind = "sintering"
[law.sintering]
friction = 0.3
EOF
cat >"$work/dihedral.toml" <<'EOF'
[law]
kind = "sintering"
[law.sintering]
dihedral_angle = 200.0
EOF
cat >"$work/both_dashpots.toml" <<'EOF'
[law]
kind = "kelvin-voigt"
[law.kelvin_voigt]
damping_ratio = 0.2
damping_rate = 2.0e4
EOF
cat >"$work/cold.toml" <<'EOF'
[law]
kind = "sintering"
[process]
temperature = -5.0
EOF
printf 'this is [not toml\n' >"$work/garbage.toml"
# case: args | what the ERROR: line must contain (every |-separated part, a Python regex)
cases=(
  "$work/negative_stiffness.toml|stiffness|-1|> ?0"
  "$work/unknown_key.toml|friction"
  "$work/dihedral.toml|dihedral_angle|200|180"
  "$work/both_dashpots.toml|damping_ratio|damping_rate"
  "$work/cold.toml|temperature|-5"
  "$work/garbage.toml|garbage.toml"
  "$work/missing.toml|missing.toml|cannot read"
  "$examples/kelvin_voigt.toml temperature -3|temperature|-3|> 0"
  "$examples/kelvin_voigt.toml speed 3|speed|temperature"
)
for case in "${cases[@]}"; do
  args=${case%%|*}
  want=${case#*|}
  set +e
  (cd "$work" && "$lmp_sd" -in "$here/tests/in.bad" -var args "$args" -log none \
    -screen "$work/bad.out" >/dev/null 2>&1)
  status=$?
  set -e
  if python3 - "$work/bad.out" "$status" "$want" <<'PY'
import re, sys
out, status, want = open(sys.argv[1]).read(), int(sys.argv[2]), sys.argv[3].split('|')
lines = [l for l in out.splitlines() if l.startswith('ERROR')]
line = lines[0] if lines else ''
missing = [w for w in want if not re.search(w, line)]
print(f"  status {status}: {line or out[-300:]}")
sys.exit(0 if status == 1 and line and not missing else 1)
PY
  then ok "(d) pair_style sinterdem $(basename "$args") stops with an ERROR: line"
  else bad "(d) pair_style sinterdem $args: expected status 1 and an ERROR: line with $want"; fi
done

if [ "$fail" -ne 0 ]; then
  echo "lammps/test.sh: some checks FAILED" >&2
  exit 1
fi
echo "lammps/test.sh: all checks passed"
