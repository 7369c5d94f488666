#!/usr/bin/env bash
# Runs the nonlinear examples of the paper (Figs. 5d, 6, 7a–b, 7c–d) into figs/ and
# copies their plots into docs/gallery/ (the images of docs/gallery.md).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-figs}
cargo build --release --quiet --bins --examples
oddrod=target/release/oddrod
mkdir -p docs/gallery
# scenario : the plots kept in the gallery
for entry in fig5d_m2:snapshots fig5d_m3:snapshots fig5d_m4:snapshots \
    fig7ab_pressure_buckling:snapshots,kymograph fig7cd_friction_quench:modes,kymograph,energy; do
  name=${entry%%:*}
  start=$SECONDS
  $oddrod run "examples/$name.toml" --out "$out/$name" --force --quiet
  echo "$name: $((SECONDS - start)) s"
  IFS=, read -ra plots <<< "${entry#*:}"
  for plot in "${plots[@]}"; do
    cp "$out/$name/$plot.png" "docs/gallery/${name}_$plot.png"
  done
done
start=$SECONDS
target/release/examples/fig6_hopf "$out/fig6"
echo "fig6_hopf: $((SECONDS - start)) s"
cp "$out/fig6/hopf.png" docs/gallery/fig6_hopf.png
echo "gallery images in docs/gallery/"
