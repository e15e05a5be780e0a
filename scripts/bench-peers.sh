#!/usr/bin/env bash
# Side-by-side run of prismview's thickness renderer against the peers of ../shared/peers on
# the two-sphere scene (DESIGN.md §14): Open3D's Embree ray casting (list_intersections) and
# VTK depth peeling through PyVista, same mesh, same camera, same machine, one run.
#
#   scripts/bench-peers.sh [OUT_DIR]          (default /tmp/prismview-peers)
#
# Writes the scene (PLY), camera (JSON), thickness images (NPY), pictures (PNG) and each tool's
# JSON into OUT_DIR, then prints the ratios against the §14 goals: thickness image ≥ 20× faster
# than Embree's listing, finished translucent frame ≥ 25× faster than VTK's, thickness within
# 1e-3 of the scene size (the larger sphere's diameter, 2) of the analytic chords.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/prismview-peers}
peers=../shared/peers
mkdir -p "$out"
py=$("$peers/setup.sh" | tail -1)
cargo build --release --quiet --example peers_scene
echo "== prismview (thickness image and finished frame, best of 7)" >&2
target/release/examples/peers_scene "$out" --repeat 7 | tee "$out/prismview.json"
echo "== Open3D / Embree" >&2
"$py" "$peers/thickness_open3d.py" --scene "$out/scene.ply" --camera "$out/camera.json" \
    --out "$out/embree.npy" --repeat 5 | tee "$out/embree.json"
echo "== VTK depth peeling (PyVista, Mesa)" >&2
"$py" "$peers/translucent_pyvista.py" --scene "$out/scene.ply" --camera "$out/camera.json" \
    --out "$out/vtk.png" --frames 5 | tee "$out/vtk.json"
"$py" "$peers/compare_thickness.py" "$out/prismview.npy" "$out/analytic.npy" --scale 2 \
    > "$out/prismview_vs_analytic.json"
"$py" "$peers/compare_thickness.py" "$out/embree.npy" "$out/analytic.npy" --scale 2 \
    > "$out/embree_vs_analytic.json"
"$py" - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
load = lambda n: json.load(open(os.path.join(out, n)))
ours, embree, vtk = load("prismview.json"), load("embree.json"), load("vtk.json")
ca, ce = load("prismview_vs_analytic.json"), load("embree_vs_analytic.json")
print()
print(f"two spheres, {ours['triangles']} triangles, {ours['width']}x{ours['height']}, "
      f"{ours['threads']} threads; load average {os.getloadavg()[0]:.1f}")
t, f = ours["thickness_s_min"], ours["frame_s_min"]
print(f"thickness image : prismview {t*1e3:7.1f} ms | Embree listing {embree['cast_s_min']*1e3:7.1f} ms"
      f" -> {embree['cast_s_min']/t:5.1f}x (goal 20x); with Embree's thickness sums "
      f"{embree['total_s_min']/t:5.1f}x")
print(f"finished frame  : prismview {f*1e3:7.1f} ms (raster+composite "
      f"{ours['frame_raster_composite_s_min']*1e3:.1f} ms) | VTK {vtk['frame_s_min']*1e3:7.1f} ms (best of 5)"
      f" -> {vtk['frame_s_min']/f:5.1f}x (goal 25x)")
for name, c in (("prismview", ca), ("Embree", ce)):
    rows = ", ".join(f"ch{x['channel']} mean {x['mae_rel']:.1e} p99 {x['p99_rel']:.1e} max {x['max_rel']:.1e}"
                     for x in c["channels"])
    print(f"error / 2 vs analytic, outside a 1-px silhouette band, {name:9s}: {rows}")
print(f"unbalanced pixels {ours['unbalanced_pixels']}, NaN pixels {ours['nan_pixels']}")
PY
