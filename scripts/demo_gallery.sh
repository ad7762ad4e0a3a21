#!/usr/bin/env bash
# The README's demo stills: runs each teaching demo (assets/scenes/demos, no video) to the time
# given below and renders its checkpoint to docs/demos/NAME.png.
#   scripts/demo_gallery.sh [DEM] [OUT]      (runs go to OUT, default out/gallery)
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n 2,4p "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
dem=${1:-build/apps/dem}
out=${2:-out/gallery}
mkdir -p "$out" docs/demos
# name, time of the still (s), size, view, colour scheme (default layers)
stills=("galton 9.5 224x384 front" "hopper 1.4 288x384 front" "drum 5 384x384 front" "collapse 1.2 448x224 front"
        "cradle 0.25 448x256 orbit" "segregation 12 384x384 front size" "gas 3 256x256 front speed")
[[ -f assets/scenes/demos/heap.toml ]] && stills+=("heap 3 448x256 orbit")
for s in "${stills[@]}"; do
  read -r name t size view colour <<< "$s"
  "$dem" run "assets/scenes/demos/$name.toml" --until "$t" --out "$out/$name" > "$out/$name.log"
  "$dem" render "$out/$name/checkpoint.bin" --png "docs/demos/$name.png" --size "$size" --view "$view" --color "${colour:-layers}" --no-overlay --png-level 9 > /dev/null
  echo "docs/demos/$name.png ($name at t = $t s)"
done
