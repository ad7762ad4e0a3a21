#!/usr/bin/env bash
# The dryer study (README, "The dryer study"; docs/STUDY.md): the paper's claims as measurements.
#   scripts/dryer_study.sh [DEM] [OUT]      (JOBS=N parallel runs, default one per core)
# 1. blockage: gap_2d and gap_3d over d/L = 1/6 .. 1/2, grain and wall friction 0 and 0.3,
#    3 seeds each (dem sweep; dem report draws the maps);
#    and 2D with maize-like sizes, free and metered;
# 2. metering: the section metered at 0.1, 0.03 and 0.01 m/s until the bottom moved 0.15 m;
# 3. guide plates: dryer.toml and dryer_guide.toml (fast preset) through a whole discharge,
#    with the Fig. 3/4 figures;
# then prints the Markdown tables of OUT/summary.md.
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n 2,10p "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
dem=${1:-build/apps/dem}
out=${2:-out/study}
jobs=${JOBS:-0}
radii=0.003333,0.005,0.006667,0.008333,0.01  # d = 6.7 .. 20 mm against L = 40 mm
mkdir -p "$out"
start=$(date +%s)

for dim in 2d 3d; do
  "$dem" sweep "assets/scenes/study/gap_$dim.toml" --set emitter.radius=$radii --set grain.friction=0,0.3 \
    --set walls.friction=0,0.3 --seeds 3 --jobs "$jobs" --out "$out/blockage_$dim"
  "$dem" report "$out/blockage_$dim" > /dev/null
done
blockage_s=$(( $(date +%s) - start ))
# 2D with maize-like sizes (6-10 mm), free and metered (the bottom at 0.1 m/s).
"$dem" sweep assets/scenes/study/gap_2d_maize.toml --set grain.friction=0,0.3 --set walls.friction=0,0.3 \
  --set release.action=remove,move --seeds 3 --until 4.5 --jobs "$jobs" \
  --out "$out/maize_2d"

for v in 0.1 0.03 0.01; do
  until=$(awk -v v=$v 'BEGIN { printf "%.4g", 0.9 + 0.15 / v }')
  "$dem" run assets/scenes/study/metering.toml --set "release.velocity=[0, -$v, 0]" --until "$until" \
    --out "$out/metering_$v" > "$out/metering_$v.log"
done

for s in dryer dryer_guide; do
  "$dem" run "assets/scenes/$s.toml" --set simulation.fidelity=fast --until 7 --out "$out/$s" \
    --figures "$out/$s/figures" > "$out/$s.log"
  "$dem" report "$out/$s" > /dev/null
done
total_s=$(( $(date +%s) - start ))

# A key's value in a measures.json (flat numbers; "null" where not measured).
json() { sed -n "s/.*\"$2\": \([^,}]*\).*/\1/p" "$1/measures.json"; }

{
  echo "## Blockage: blocked seeds of 3, and the mean share discharged by the end (d/L with L = 40 mm;"
  echo "friction: grains / walls; free discharge from 0.9 s to 2.5 s)"
  echo
  echo "| d/L | 2D 0 / 0 | 2D 0.3 / 0 | 2D 0 / 0.3 | 2D 0.3 / 0.3 | 3D 0 / 0 | 3D 0.3 / 0 | 3D 0 / 0.3 | 3D 0.3 / 0.3 |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  awk -F, '
    FNR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; dim = FILENAME ~ /blockage_2d/ ? "2D" : "3D"; next }
    {
      key = $col["emitter.radius"] SUBSEP dim SUBSEP $col["grain.friction"] SUBSEP $col["walls.friction"]
      runs[key]++; if ($col["status"] == "ok" && $col["blocked"] == 1) blocked[key]++
      if ($col["grains_placed"] > 0) left[key] += $col["grains_exited"] / $col["grains_placed"]
      if (!($col["emitter.radius"] in r)) { r[$col["emitter.radius"]] = 1; rs[++n] = $col["emitter.radius"] }
    }
    END {
      for (i = 2; i <= n; ++i)  # insertion sort, ascending (POSIX awk has no sort)
        for (j = i; j > 1 && rs[j - 1] + 0 > rs[j] + 0; --j) { t = rs[j]; rs[j] = rs[j - 1]; rs[j - 1] = t }
      for (i = 1; i <= n; ++i) {
        line = sprintf("| %.3g |", 2 * rs[i] / 0.04)
        split("2D 3D", dims, " ")
        for (d = 1; d <= 2; ++d)
          for (w = 0; w <= 1; ++w)
            for (g = 0; g <= 1; ++g) {
              key = rs[i] SUBSEP dims[d] SUBSEP (g ? "0.3" : "0") SUBSEP (w ? "0.3" : "0")
              line = line sprintf(" %d/%d, %.0f %% |", blocked[key], runs[key], 100 * left[key] / runs[key])
            }
        print line
      }
    }' "$out/blockage_2d/sweep.csv" "$out/blockage_3d/sweep.csv"
  echo
  echo "## 2D, maize-like sizes (d = 6-10 mm, mostly 7 mm): blocked seeds of 3, share discharged by 4.5 s"
  echo
  echo "| friction grains / walls | free discharge | metered at 0.1 m/s |"
  echo "| --- | --- | --- |"
  awk -F, '
    FNR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; next }
    { key = $col["grain.friction"] " / " $col["walls.friction"] SUBSEP $col["release.action"]
      runs[key]++; if ($col["status"] == "ok" && $col["blocked"] == 1) blocked[key]++
      if ($col["grains_placed"] > 0) left[key] += $col["grains_exited"] / $col["grains_placed"] }
    END {
      split("0 / 0,0.3 / 0,0 / 0.3,0.3 / 0.3", f, ",")
      for (i = 1; i <= 4; ++i)
        printf "| %s | %d/%d, %.0f %% | %d/%d, %.0f %% |\n", f[i], blocked[f[i] SUBSEP "remove"], runs[f[i] SUBSEP "remove"],
               100 * left[f[i] SUBSEP "remove"] / runs[f[i] SUBSEP "remove"], blocked[f[i] SUBSEP "move"],
               runs[f[i] SUBSEP "move"], 100 * left[f[i] SUBSEP "move"] / runs[f[i] SUBSEP "move"]
    }' "$out/maize_2d/sweep.csv"
  echo
  echo "## Metering speed (the section until the bottom moved 0.15 m)"
  echo
  echo "| bottom speed, m/s | discharged | FIFO index | out of order | residence spread x speed, m | Lacey |"
  echo "| --- | --- | --- | --- | --- | --- |"
  for v in 0.1 0.03 0.01; do
    d="$out/metering_$v"
    awk -v v=$v -v n="$(json "$d" grains_exited)" -v f="$(json "$d" fifo_index)" -v o="$(json "$d" fifo_out_of_order)" \
      -v s="$(json "$d" residence_spread_s)" -v l="$(json "$d" lacey_final)" \
      'BEGIN { printf "| %s | %d | %.3f | %.1f %% | %.4f | %.3f |\n", v, n, f, 100 * o, s * v, l }'
  done
  echo
  echo "## Guide plates (fast preset, bottom at 0.1 m/s, to 7 s)"
  echo
  echo "| scene | grains | discharged | left above the outlet | FIFO index | residence mean, s | spread, s | Lacey at 1.7 s | Lacey at 2.6 s |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  for s in dryer dryer_guide; do
    d="$out/$s"
    mid=$(awk -F, 'NR > 1 && $1 >= 1.7 { print $2; exit }' "$d/mixing.csv")
    last=$(awk -F, 'NR > 1 && $1 >= 2.6 { print $2; exit }' "$d/mixing.csv")
    awk -v s=$s -v p="$(json "$d" grains_placed)" -v n="$(json "$d" grains_exited)" -v a="$(json "$d" grains_above_outlet)" \
      -v f="$(json "$d" fifo_index)" -v m="$(json "$d" residence_mean_s)" -v sp="$(json "$d" residence_spread_s)" \
      -v mid="$mid" -v last="$last" \
      'BEGIN { printf "| %s | %d | %d | %d | %.3f | %.3f | %.3f | %.3f | %.3f |\n", s, p, n, a, f, m, sp, mid, last }'
  done
  echo
  echo "Wall time: blockage sweep ${blockage_s} s, whole study ${total_s} s (JOBS=${jobs}; 0 is one per core)."
} > "$out/summary.md"
cat "$out/summary.md"
