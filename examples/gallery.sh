#!/usr/bin/env bash
# Runs the examples of the paper (Figs. 2–4 by simulation, 5d, 6, 7a–b, 7c–d) and the
# scenes with contact and obstacles into figs/, and copies their plots into docs/gallery/
# (the images of docs/gallery.md).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-figs}
cargo build --release --quiet --bins --examples
oddrod=target/release/oddrod
mkdir -p docs/gallery
# scenario : the plots kept in the gallery
for entry in fig5d_m2:snapshots fig5d_m3:snapshots fig5d_m4:snapshots \
    fig7ab_pressure_buckling:snapshots,kymograph fig7cd_friction_quench:modes,kymograph,energy \
    flat_prestress_travelling:snapshots,kymograph ring_collapse_contact:snapshots \
    ring_on_a_wall:snapshots rope_over_a_disc:snapshots \
    ring_in_a_cradle:snapshots disc_pushes_ring:snapshots \
    arch_snap_by_turning:kymograph two_rings_collide:snapshots rings_in_a_box:snapshots; do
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
start=$SECONDS
target/release/examples/fig234_flat "$out/fig234"
echo "fig234_flat: $((SECONDS - start)) s"
for name in fig2_flat_inertial fig3_flat_prestress fig4a_flat_friction fig4b_flat_friction; do
  cp "$out/fig234/$name.png" "docs/gallery/$name.png"
done
echo "gallery images in docs/gallery/"
