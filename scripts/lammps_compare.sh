#!/bin/sh
# Times the same settled packing in this engine (1 thread) and in LAMMPS (1 MPI rank) and prints
# both figures and their ratio. Needs the Debian `lammps` package (lmp) and a built `dem`.
#
#   scripts/lammps_compare.sh [N] [SETTLE_S] [STEPS]      (defaults: 50000 0.35 1000)
#   scripts/lammps_compare.sh input MU DATA STEPS          prints the LAMMPS input for friction MU
#                                                          on the data file DATA (what the timing
#                                                          runs; scripts/device_lammps.sh uses it)
#   env: DEM=path/to/dem (default build/apps/dem), CACHE=folder for settled states (out/bench-cache),
#        KERNEL=simd|scalar, THREADS=1, RANKS=1 (LAMMPS MPI ranks, via mpirun when > 1),
#        ROUNDS=3 (the two codes run alternately this many times; the best figure of each is
#        compared, so a slow spell of a shared machine does not land on one code only)
#
# The packing: the paper's grains (d = 0.01 m, rho = 1000 kg/m^3, kn = ks = 5.5e5 N/m, walls
# 3e6 N/m, restitution 0.5, dt = 5e-6 s) dropped into a walled box and settled by `dem bench pack`;
# its settled positions and velocities are written as a LAMMPS data file, so both codes time the
# very same state. LAMMPS runs pair gran/hooke (frictionless) and gran/hooke/history (friction
# 0.5) with the same normal damping: gran/hooke's F_n = kn delta - m_eff gamma_n v_n is Eq. 3
# with gamma_n = mu_n, so gamma_n = 2 zeta sqrt(kn / m_eff), zeta from the restitution.
set -eu

# Prints the LAMMPS input for friction $1 on data file $2 (an absolute path), timing $3 steps.
# Damping coefficients from restitution 0.5 (docs/MODEL.md, "Damping as a restitution coefficient").
lammps_input() {
  mu=$1; data=$2; steps=$3
  read GN_PP GN_W <<EOF2
$(awk 'BEGIN { e = 0.5; pi = 3.14159265358979; l = log(e); z = -l / sqrt(pi * pi + l * l);
  m = 1000 * 4 / 3 * pi * 0.005 ^ 3; printf "%.9g %.9g\n", 2 * z * sqrt(5.5e5 / (m / 2)), 2 * z * sqrt(3e6 / m) }')
EOF2
  W=$(awk '/xlo xhi/ { print $2 }' "$data")
  D=$(awk '/zlo zhi/ { print $2 }' "$data")
  if [ "$mu" = 0 ]; then
    PAIR="gran/hooke 5.5e5 NULL $GN_PP 0 0.0 1"; WALL="hooke 3e6 NULL $GN_W 0 0.0 1"
  else
    PAIR="gran/hooke/history 5.5e5 5.5e5 $GN_PP 0 $mu 1"; WALL="hooke/history 3e6 3e6 $GN_W 0 $mu 1"
  fi
  cat <<EOF2
units si
atom_style sphere
boundary f fm f
newton off
comm_modify vel yes
read_data $data
pair_style $PAIR
pair_coeff * *
neighbor 0.002 bin
neigh_modify delay 0 every 1 check yes
timestep 5e-6
fix integrate all nve/sphere
fix grav all gravity 9.81 vector 0 -1 0
fix wx all wall/gran $WALL xplane 0 $W
fix wy all wall/gran $WALL yplane 0 NULL
fix wz all wall/gran $WALL zplane 0 $D
thermo 1000
run 100
run $steps
EOF2
}
if [ "${1:-}" = input ]; then
  lammps_input "$2" "$3" "$4"
  exit 0
fi

N=${1:-50000}
SETTLE=${2:-0.35}
STEPS=${3:-1000}
DEM=${DEM:-build/apps/dem}
CACHE=${CACHE:-out/bench-cache}
KERNEL=${KERNEL:-simd}
THREADS=${THREADS:-1}
RANKS=${RANKS:-1}
ROUNDS=${ROUNDS:-3}
command -v lmp >/dev/null 2>&1 || { echo "lammps_compare: 'lmp' not found (apt-get install -y lammps)" >&2; exit 1; }
[ -x "$DEM" ] || { echo "lammps_compare: $DEM not found or not executable (set DEM=...)" >&2; exit 1; }
mkdir -p "$CACHE"
CACHE=$(cd "$CACHE" && pwd)  # LAMMPS runs in a scratch folder: the data file needs an absolute path
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

for MU in 0 0.5; do
  DATA="$CACHE/pack_n${N}_mu${MU}_t${SETTLE}.data"
  ours() {
    "$DEM" bench pack --n "$N" --settle "$SETTLE" --friction "$MU" --steps "$STEPS" --repeat 3 \
      --threads "$THREADS" --kernel "$KERNEL" --cache "$CACHE" --lammps-data "$DATA" --json
  }
  OURS=$(ours)
  ARCH=$(echo "$OURS" | sed -n 's/.*"arch": "\([^"]*\)".*/\1/p')
  CPP=$(echo "$OURS" | sed -n 's/.*"contacts_per_particle": \([0-9.]*\).*/\1/p')
  lammps_input "$MU" "$DATA" "$STEPS" > "$WORK/in.pack"
  if [ "$RANKS" -gt 1 ]; then LMP="mpirun --allow-run-as-root -np $RANKS lmp"; else LMP="lmp"; fi
  OUR_PPS=0; LMP_PPS=0; ROUND_RATIOS=""
  r=0
  while [ "$r" -lt "$ROUNDS" ]; do
    r=$((r + 1))
    [ "$r" -gt 1 ] && OURS=$(ours)
    O=$(echo "$OURS" | sed -n 's/.*"particle_steps_per_s": \([0-9.e+]*\).*/\1/p')
    (cd "$WORK" && $LMP -in in.pack -log log.lammps -screen none) || { echo "lammps_compare: lmp failed, see its log:" >&2; tail -20 "$WORK/log.lammps" >&2; exit 1; }
    LOOP=$(grep "^Loop time" "$WORK/log.lammps" | tail -1 | awk '{ print $4 }')
    ATOMS=$(grep "^Loop time" "$WORK/log.lammps" | tail -1 | awk '{ print $(NF-1) }')
    L=$(awk -v a="$ATOMS" -v s="$STEPS" -v t="$LOOP" 'BEGIN { printf "%.4g", a * s / t }')
    ROUND_RATIOS="$ROUND_RATIOS $(awk -v o="$O" -v l="$L" 'BEGIN { printf "%.2f", o / l }')"
    OUR_PPS=$(awk -v a="$OUR_PPS" -v b="$O" 'BEGIN { print (b > a ? b : a) }')
    LMP_PPS=$(awk -v a="$LMP_PPS" -v b="$L" 'BEGIN { print (b > a ? b : a) }')
  done
  RATIO=$(awk -v o="$OUR_PPS" -v l="$LMP_PPS" 'BEGIN { printf "%.2f", o / l }')
  STYLE=$( [ "$MU" = 0 ] && echo gran/hooke || echo gran/hooke/history )
  echo "friction $MU, $N grains ($CPP contacts/particle): dem ($KERNEL, $ARCH, $THREADS thread) $(printf %.4g "$OUR_PPS") particle-steps/s;" \
       "LAMMPS $STYLE ($RANKS rank) $(printf %.4g "$LMP_PPS") particle-steps/s ($ATOMS atoms); best of $ROUNDS each," \
       "ratio $RATIO (per round:$ROUND_RATIOS)"
done
