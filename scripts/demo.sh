#!/usr/bin/env bash
# `make demo`: runs the dryer scene and renders it (MP4, PNG frames, Fig. 3/4 style figures).
set -euo pipefail
dem=${1:-build/apps/dem}
out=${2:-out}
dir="$out/dryer"
rm -rf "$dir"
mkdir -p "$dir"
"$dem" info assets/scenes/dryer.toml
echo
"$dem" run assets/scenes/dryer.toml --out "$dir" \
  --video "$dir/dryer.mp4" --frames "$dir/frames" --every 30 --figures "$dir/figures"
"$dem" report "$dir"
echo
echo "results in $dir/:"
echo "  dryer.mp4                   the run (H.264, coloured fill batches)"
echo "  figures/fig3_layers_*.png   Fig. 3 style: fill batches as colour bands (first-in first-out)"
echo "  figures/fig4_halves_*.png   Fig. 4 style: left/right halves at release (lateral mixing)"
echo "  frames/                     every 30th video frame as PNG"
echo "  series.csv                  time, particles, kinetic energy, discharged, max overlap, contacts, energy account"
echo "  report.html                 the measures and their plots on one page (report.md: the same)"
echo "  exits.csv, measures.json    each grain's exit; flow rate, residence, FIFO index, Lacey mixing"
echo "  snapshot_*.vtp              VTK snapshots (ParaView, OVITO)"
echo "  checkpoint.bin              continue with: $dem run --restart $dir/checkpoint.bin --until 4"
