#!/usr/bin/env bash
# Usage: tools/gauge_hashes.sh <sph binary> <out folder>
# Runs every shipped scene file briefly at a small resolution, in f64 and in
# f32, and prints a hash of each gauges.csv: run it with the binaries of two
# commits and diff the outputs to show that a change keeps the bits.
set -u
BIN=$1; OUT=$2; mkdir -p "$OUT"
SCN=$(cd "$(dirname "$0")/../scenes" && pwd)
[ -n "${SCENES:-}" ] && SCN=$SCENES
run() { # name file t_end extra...
  local name=$1 file=$2 t=$3; shift 3
  for prec in f64 f32; do
    local d="$OUT/$name-$prec"; rm -rf "$d"
    "$BIN" run "$SCN/$file" --out "$d" --threads 2 --set run.t_end=$t --set "solver.precision=\"$prec\"" --set output.frames=0 --set "output.snapshots=[]" "$@" > "$d.log" 2>&1 || echo "FAIL $name $prec (see $d.log)"
    for f in gauges.csv; do [ -f "$d/$f" ] && echo "$(sha256sum < "$d/$f" | cut -c1-16) $name-$prec/$f"; done
  done
}
run dam_break dam_break.toml 0.06 --set 'parameters.dx="a / 12"'
run bed dam_break_bed.toml 0.1 --set 'parameters.dx="bed_depth / 2"'
run bed_bingham dam_break_bed_bingham.toml 0.05 --set 'parameters.dx="bed_depth / 2"'
run bed_sediment dam_break_bed_sediment.toml 0.05 --set 'parameters.dx="bed_depth / 2"'
run slope dam_break_slope.toml 0.05 --set 'parameters.dx=0.02'
run val2d dualsphysics_val2d.toml 0.02 --set 'parameters.dx=0.02'
run dsph3d dualsphysics_dambreak3d.toml 0.02 --set 'parameters.dx=0.04'
run incl inclined_plane.toml 0.05
run spheric spheric_test2.toml 0.03 --set parameters.dx=0.08
run two_fluids two_fluids_wall.toml 0.02 --set parameters.dx=0.01
run bingham bingham_dam_break.toml 0.05 --set 'parameters.dx="H / 12"'
