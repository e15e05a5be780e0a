#!/usr/bin/env bash
# Independent watertightness check (issue 4, 5): exports the demo pattern, the demo sample solid
# and, when ../shared/data is present, the Norilsk sample solid with `prismview export-mesh`, and
# has trimesh (from the peers' virtual environment, ../shared/peers/setup.sh) check each PLY:
# is_watertight and is_winding_consistent, no zero-area face, each connected component of positive
# volume (faces outward), and for the pattern one component of Euler number 2. A sample solid may have several
# components (separate clusters of samples) and handles (a ring of samples around a gap).
#
#   scripts/check-watertight.sh [OUT_DIR]          (default /tmp/prismview-watertight)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/prismview-watertight}
mkdir -p "$out"
py=$(../shared/peers/setup.sh | tail -1)
cargo build --release --quiet
pv=target/release/prismview
meshes=()
for e in 1e-2 1e-3 1e-4; do
  "$pv" export-mesh --pattern data/demo-pattern.toml --max-error "$e" --out "$out/pattern-$e.ply"
  meshes+=("$out/pattern-$e.ply")
done
for e in 1e-2 1e-3; do
  "$pv" export-mesh --samples data/demo-samples.csv --max-error "$e" --out "$out/samples-$e.ply"
  meshes+=("$out/samples-$e.ply")
done
if [[ -f ../shared/data/Schoneveld2020.csv ]]; then
  "$pv" export-mesh --samples ../shared/data/Schoneveld2020.csv --out "$out/norilsk.ply"
  meshes+=("$out/norilsk.ply")
fi
"$py" - "${meshes[@]}" <<'PY'
import sys, trimesh
bad = 0
for path in sys.argv[1:]:
    m = trimesh.load(path, process=False)
    parts = m.split(only_watertight=False)
    genus = sorted((2 - p.euler_number) // 2 for p in parts)
    outward = all(p.volume > 0 for p in parts)
    flat = int((m.area_faces == 0).sum())
    ok = m.is_watertight and m.is_winding_consistent and outward and flat == 0
    if "pattern" in path:  # a pattern is one sphere-like closed surface (issue 4)
        ok = ok and len(parts) == 1 and m.euler_number == 2
    bad += not ok
    print(f"{path}: {len(m.faces)} faces, watertight {m.is_watertight}, "
          f"winding consistent {m.is_winding_consistent}, {len(parts)} component(s) of genus "
          f"{genus}, every component's volume > 0 {outward}, {flat} zero-area faces, total volume {m.volume:.6g} "
          f"-> {'ok' if ok else 'FAIL'}")
sys.exit(1 if bad else 0)
PY
