#!/usr/bin/env bash
# Regenerates docs/accuracy/: `dem accuracy` on the binary impact, the dryer (2.6 s of flow) and
# the hopper demo (a frictional flow, 2.5 s) with the default knob set, as tables (.txt), rows (.csv), plots (.png) and Markdown
# tables (.md), which it also writes into README.md and docs/ACCURACY.md between their
# `<!-- accuracy:NAME -->` and `<!-- /accuracy:NAME -->` lines. About eight minutes on the
# 2-core development machine, nearly all of it the dryer.
#   scripts/accuracy_table.sh [DEM] [OUT]
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n 2,7p "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
dem=${1:-build/apps/dem}
out=${2:-docs/accuracy}
mkdir -p "$out"

# CSV rows -> a Markdown table. Fractions as percentages with 2 significant digits.
markdown() {  # markdown CSV impact|flow [KNOBS: a regex of the knobs to keep]
  awk -F, -v kind="$2" -v keep="${3:-.}" '
    function pct(x) { if (x == "") return "-"; return sprintf("%.2g %%", 100 * x) }
    function num(x) { return sprintf("%.3g", x) }
    function pts(x) { if (x == "") return "-"; return sprintf("%.2g", x) }
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    $col["knob"] !~ keep { next }
    {
      name = $col["knob"] ($col["value"] == "" ? "" : " = " $col["value"])
      if ($col["error"] != "") { printf "| %s | refused or failed: %s |\n", name, $col["error"]; next }
      if (kind == "impact") {
        if (!header) { print "| run | dt s | steps | speed-up | e vs asked | t_c vs closed form | peak overlap vs closed form |"
                       print "| --- | --- | --- | --- | --- | --- | --- |"; header = 1 }
        printf "| %s | %s | %d | %sx | %s | %s | %s |\n", name, num($col["dt"]), $col["steps"], num($col["speedup"]),
               pct($col["closed_restitution"]), pct($col["closed_contact_time"]), pct($col["closed_peak_overlap"])
      } else {
        if (!header) { print "| run | dt s | wall s | speed-up | discharge | residence mean | residence spread | bed height | largest overlap | FIFO index | mixing index |"
                       print "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"; header = 1 }
        printf "| %s | %s | %s | %sx | %s | %s | %s | %s | %s | %s | %s |\n", name, num($col["dt"]), num($col["wall_s"]), num($col["speedup"]),
               pct($col["discharge"]), pct($col["residence_mean"]), pct($col["residence_spread"]), pct($col["bed_height"]),
               pct($col["max_overlap"]), pts($col["fifo"]), pts($col["mixing"])
      }
    }' "$1"
}

# Replaces the lines between <!-- accuracy:NAME --> and <!-- /accuracy:NAME --> in FILE.
splice() {  # splice FILE NAME TABLE
  [[ -f $1 ]] || return 0
  awk -v name="$2" -v table="$3" '
    $0 == "<!-- accuracy:" name " -->" { print; while ((getline line < table) > 0) print line; skip = 1; next }
    $0 == "<!-- /accuracy:" name " -->" { skip = 0 }
    !skip { print }' "$1" > "$1.tmp"
  mv "$1.tmp" "$1"
}

for s in impact dryer hopper; do
  kind=flow
  [[ $s == impact ]] && kind=impact
  scene=assets/scenes/$s.toml
  [[ $s == hopper ]] && scene=assets/scenes/demos/hopper.toml
  "$dem" accuracy "$scene" --csv "$out/$s.csv" --plot "$out/$s.png" > "$out/$s.txt.tmp"
  mv "$out/$s.txt.tmp" "$out/$s.txt"
  markdown "$out/$s.csv" "$kind" > "$out/$s.md"
  splice docs/ACCURACY.md "$s" "$out/$s.md"
  # The README keeps the rows that decide something (the whole table is in docs/ACCURACY.md).
  markdown "$out/$s.csv" "$kind" '^(reference|as_written|softening|dt_safety|law|fidelity)$' > "$out/$s.readme.md"
  splice README.md "$s" "$out/$s.readme.md"
  rm "$out/$s.readme.md"
  echo "$out/$s.txt, .csv, .png, .md"
done
