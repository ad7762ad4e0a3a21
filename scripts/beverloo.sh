#!/usr/bin/env bash
# Beverloo's law: the flow rate against the orifice width D, two seeds each, then
# W = C (D - k d)^n fitted by gnuplot with n free and with Beverloo's n. Writes OUT/beverloo.csv,
# OUT/beverloo.png and prints a Markdown table.
#   scripts/beverloo.sh [DEM] [OUT]        2D: the hopper demo's slot, D = 4 to 11 d (n = 3/2)
#   scripts/beverloo.sh --3d [DEM] [OUT]   3D: the funnel demo's STL cone, outlet D = 4 to 9 d (n = 5/2)
# JOBS=N parallel runs (default 2, one thread each in 3D).
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n 2,8p "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
dim=2
if [[ ${1:-} == --3d ]]; then dim=3; shift; fi
dem=${1:-build/apps/dem}
out=${2:-out/beverloo$([[ $dim == 3 ]] && echo 3d)}
jobs=${JOBS:-2}
d=0.004  # m, the mean grain diameter of hopper.toml and funnel.toml
mkdir -p "$out"
command -v gnuplot > /dev/null || { echo "beverloo.sh: gnuplot is needed for the fit (apt-get install gnuplot-nox)" >&2; exit 1; }
here=$(cd "$(dirname "$0")/.." && pwd)

runs=()
if [[ $dim == 2 ]]; then
  # One run per (D, seed): the floor's inner edges and the gate follow D.
  sizes="0.016 0.020 0.024 0.028 0.032 0.036 0.040 0.044"; power=1.5
  for D in $sizes; do for seed in 1 2; do runs+=("$D $seed"); done; done
  printf '%s\n' "${runs[@]}" | xargs -P "$jobs" -L 1 bash -c '
    D=$0 seed=$1 h=$(awk -v D=$0 "BEGIN { print D / 2 }")
    "'"$dem"'" run assets/scenes/demos/hopper.toml --out "'"$out"'/D${D}_s$seed" --set simulation.seed=$seed \
      --set "wall.floor_left.max=[-$h, 0, 1]" --set "wall.floor_right.min=[$h, -0.01, -1]" \
      --set "wall.gate.min=[-$h, -0.01, -1]" --set "wall.gate.max=[$h, 0, 1]" > "'"$out"'/D${D}_s$seed.log"'
else
  # One funnel per D (the cone's slope and the outlet's height y = -0.05 kept, so the gate and
  # the outlet plane stay), filled from 2 cm up so no fill site lies in a narrower cone's wall.
  sizes="0.016 0.020 0.024 0.028 0.032 0.036"; power=2.5
  for D in $sizes; do
    python3 "$here/scripts/funnel_stl.py" "$out/funnel_D$D.stl" --outlet "$(awk -v D=$D 'BEGIN { print D / 2 }')" --outlet-y -0.05
    for seed in 1 2; do runs+=("$D $seed"); done
  done
  printf '%s\n' "${runs[@]}" | xargs -P "$jobs" -L 1 bash -c '
    D=$0 seed=$1
    "'"$dem"'" run assets/scenes/demos/funnel.toml --out "'"$out"'/D${D}_s$seed" --threads 1 --set simulation.seed=$seed \
      --set "wall.funnel.file=\"'"$(cd "$out" && pwd)"'/funnel_D$D.stl\"" --set "emitter.min=[-0.034, 0.02, -0.034]" \
      > "'"$out"'/D${D}_s$seed.log"'
fi

echo "D_m,seed,flow_rate_grains_per_s,grains_exited,blocked" > "$out/beverloo.csv"
for r in "${runs[@]}"; do
  set -- $r
  j="$out/D$1_s$2/measures.json"
  w=$(sed -n 's/.*"flow_rate_grains_per_s": *\([^,]*\),.*/\1/p' "$j")
  n=$(sed -n 's/.*"grains_exited": *\([0-9]*\),.*/\1/p' "$j")
  b=$(sed -n 's/.*"blocked": *\([01]\),.*/\1/p' "$j")
  echo "$1,$2,$w,$n,$b" >> "$out/beverloo.csv"
done

# Fits on the rates of the runs that did not jam: n free, then Beverloo's n; C starts from the
# largest orifice's rate.
cinit=$(tail -n +2 "$out/beverloo.csv" | awk -F, -v d=$d -v p=$power '$5 == 0 && $1 > D { D = $1; W = $3 }
  END { print (D > 1.5 * d) ? W / (D - 1.5 * d) ^ p : 1e5 }')
fit=$(gnuplot 2>&1 <<GP
set datafile separator ","
set fit quiet nolog
d = $d
C = $cinit; k = 1.5; n = $power
f(x) = C * (x - k * d)**n
fit f(x) "$out/beverloo.csv" every ::1 using 1:(\$5 == 0 ? \$3 : 1/0) via C, k, n
print sprintf("free %.6g %.4g %.4g %.3g %.3g", C, k, n, n_err, k_err)
C2 = C; k2 = k
g(x) = C2 * (x - k2 * d)**$power
fit g(x) "$out/beverloo.csv" every ::1 using 1:(\$5 == 0 ? \$3 : 1/0) via C2, k2
print sprintf("fixed %.6g %.4g", C2, k2)
set terminal pngcairo size 800,560 noenhanced
set output "$out/beverloo.png"
set xlabel "orifice width D (m)"
set ylabel "flow rate (grains/s)"
set key left top
set grid
set title sprintf("Beverloo, ${dim}D: fitted power n = %.2f +- %.2f (Beverloo ${dim}D: $power)", n, n_err)
plot "$out/beverloo.csv" every ::1 using 1:(\$5 == 0 ? \$3 : 1/0) with points pt 7 ps 1.3 title "runs (2 seeds)", \
     f(x) with lines lw 2 title sprintf("C (D - %.2f d)^%.2f", k, n), \
     g(x) with lines lw 2 dt 2 title sprintf("C (D - %.2f d)^$power", k2)
GP
)
free=$(echo "$fit" | grep '^free')
fixed=$(echo "$fit" | grep '^fixed')
read -r _ C k n nerr kerr <<< "$free"
read -r _ C2 k2 <<< "$fixed"
echo "| D (mm) | D / d | flow rate, seeds 1 / 2 (grains/s; jammed: the discharge stalled) |"
echo "| --- | --- | --- |"
tail -n +2 "$out/beverloo.csv" | awk -F, -v d=$d '{ r[$1] = r[$1] (r[$1] == "" ? "" : " / ") ($5 == 1 ? "jammed" : sprintf("%.0f", $3)) }
  END { for (D in r) printf "| %.0f | %.0f | %s |\n", D * 1000, D / d, r[D] }' | sort -t'|' -k2 -n
echo
echo "fit, n free: W = $C (D - $k d)^$n (n +- $nerr); n = $power: W = $C2 (D - $k2 d)^$power"
echo "wrote $out/beverloo.csv, $out/beverloo.png"
