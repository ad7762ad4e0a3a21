#!/usr/bin/env bash
# The rotating drum's free-surface angle against its speed: the drum demo turned at omega =
# 0.5 to 6 rad/s (Froude number Fr = omega^2 R / g, R = 0.1 m), two seeds each, the surface
# angle sampled from 2.5 s to 6 s (measures.json). Writes OUT/drum_sweep.csv, OUT/drum_sweep.png
# (gnuplot) and prints a Markdown table.
#   scripts/drum_sweep.sh [DEM] [OUT]      JOBS=N parallel runs (default 2, one thread each)
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n 2,6p "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
dem=${1:-build/apps/dem}
out=${2:-out/drum_sweep}
jobs=${JOBS:-2}
mkdir -p "$out"
speeds="0.5 1 2 4 6"
runs=()
for w in $speeds; do for seed in 1 2; do runs+=("$w $seed"); done; done
# The shell and both end plates turn together.
printf '%s\n' "${runs[@]}" | xargs -P "$jobs" -L 1 bash -c '
  w=$0 seed=$1
  "'"$dem"'" run assets/scenes/demos/drum.toml --out "'"$out"'/w${w}_s$seed" --threads 1 --until 6 \
    --set simulation.seed=$seed --set output.surface_from=2.5 --set "wall.shell.angular_velocity=[0, 0, $w]" \
    --set "wall.front.angular_velocity=[0, 0, $w]" --set "wall.back.angular_velocity=[0, 0, $w]" \
    > "'"$out"'/w${w}_s$seed.log"'

echo "omega_rad_s,froude,seed,surface_angle_deg,spread_deg" > "$out/drum_sweep.csv"
for r in "${runs[@]}"; do
  set -- $r
  j="$out/w$1_s$2/measures.json"
  a=$(sed -n 's/.*"surface_angle_deg": *\([^,]*\),.*/\1/p' "$j")
  s=$(sed -n 's/.*"surface_angle_spread_deg": *\([^,]*\),.*/\1/p' "$j")
  echo "$1,$(awk -v w=$1 'BEGIN { printf "%.4g", w * w * 0.1 / 9.81 }'),$2,$a,$s" >> "$out/drum_sweep.csv"
done

if command -v gnuplot > /dev/null; then
  gnuplot <<GP
set datafile separator ","
set terminal pngcairo size 800,560 noenhanced
set output "$out/drum_sweep.png"
set logscale x
set xlabel "Froude number omega^2 R / g"
set ylabel "free-surface angle (degrees)"
set grid
set key left top
set title "Rotating drum (R = 0.1 m, 1200 grains, friction 0.5): the surface's angle against speed"
plot "$out/drum_sweep.csv" every ::1 using 2:4:5 with yerrorbars pt 7 ps 1.2 title "runs (mean +- spread over the samples)"
GP
else
  echo "drum_sweep.sh: gnuplot not found, no plot (apt-get install gnuplot-nox)" >&2
fi

echo "| omega (rad/s) | Fr | angle, seeds 1 / 2 (degrees) |"
echo "| --- | --- | --- |"
tail -n +2 "$out/drum_sweep.csv" | awk -F, '{ key = $1 "|" $2; v[key] = v[key] (v[key] == "" ? "" : " / ") sprintf("%.1f +- %.1f", $4, $5); if (!(key in seen)) { seen[key] = 1; order[++n] = key } }
  END { for (i = 1; i <= n; ++i) { split(order[i], p, "|"); printf "| %s | %s | %s |\n", p[1], p[2], v[order[i]] } }'
