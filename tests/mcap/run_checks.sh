#!/usr/bin/env bash
# The MCAP output read back by independent implementations (check_mcap.js, Node with the
# packages pinned in tests/mcap/package-lock.json, installed by tools/setup.sh):
#   run_checks.sh FOOTHOLDS MCAP_GRID_FIXTURE DATASETS
# Exit 77 (skipped) without node or the packages.
set -euo pipefail
cli="$1" fixture="$2" data="$(cd "$3" && pwd)"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if ! command -v node >/dev/null || [ ! -d "$here/node_modules/@mcap/core" ]; then
  echo "skipped: needs node and 'npm ci' in tests/mcap (tools/setup.sh does both)"
  exit 77
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
check() { node "$here/check_mcap.js" "$@"; }
stairs="$data/real/ori_entrance_stairs_06.pcd"
origin="--sensor-origin -0.029,-0.006,0.988"

echo "== a run on a cloud file"
"$cli" run "$stairs" --com 1.6,0.85,1.5 --vel 1.2,0,0 $origin --no-images -q \
  --out "$work/run" --mcap "$work/run.mcap"
check "$work/run.mcap" --run "$work/run" --frame world

echo "== a run with a swing (the fall and the chosen step)"
"$cli" run "$stairs" --com 1.6,0.85,1.5 --vel 1.2,0,0 $origin --swing-time 0.3 --no-images -q \
  --out "$work/swing" --mcap "$work/swing.mcap"
check "$work/swing.mcap" --run "$work/swing" --frame world

echo "== every message of a ROS 2 recording, the robot's state from TF"
"$cli" run "$data/ros2/walk_zstd.mcap" --topic /camera/points --fixed-frame odom \
  --base-frame base_link --com-offset 0.05,0,0.5 --push-speed 1.0 --no-images -q \
  --out "$work/walk" --mcap "$work/walk.mcap"
check "$work/walk.mcap" --run "$work/walk" --recording "$data/ros2/walk_zstd.mcap" \
  --topic /camera/points --frame odom

echo "== a recording's cloud in its own frame, levelled by --up (a /tf_static ties the frames)"
"$cli" run "$data/ros2/walk_lz4.mcap" --topic /camera/points --time 0 \
  --up -0.479426,0,0.877583 --com 0.6,0,-0.25 --vel 1.6,0,0 --no-images -q \
  --out "$work/up" --mcap "$work/up.mcap"
check "$work/up.mcap" --run "$work/up" --frame world --tf-child camera_link

echo "== an atlas: every push, the raster as a grid_map"
"$cli" atlas "$stairs" --com 1.6,0.85,1.5 --speeds 0.6:1.5:0.3 --directions 6 $origin \
  --no-images -q --out "$work/atlas" --mcap "$work/atlas.mcap"
check "$work/atlas.mcap" --atlas "$work/atlas" --frame world

echo "== an atlas in steps: the raster's steps layer too"
"$cli" atlas "$stairs" --com 1.6,0.85,1.5 --speeds 1.0:1.6:0.3 --directions 4 $origin \
  --swing-time 0.25 --max-steps 2 --no-images -q --out "$work/atlas2" --mcap "$work/atlas2.mcap"
check "$work/atlas2.mcap" --atlas "$work/atlas2" --frame world

echo "== a batch: one MCAP per run, in its folder"
cat > "$work/manifest.csv" <<CSV
name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,origin_x,origin_y,origin_z
a,$stairs,1.6,0.85,1.5,1.2,0,0,-0.029,-0.006,0.988
b,$stairs,1.6,0.85,1.5,0.8,0,0,-0.029,-0.006,0.988
CSV
"$cli" batch "$work/manifest.csv" --out "$work/batch" --no-images --mcap -q -j 1
for id in a b; do check "$work/batch/$id/footholds.mcap" --run "$work/batch/$id" --frame world; done

echo "== grid_map's index conventions on a non-square raster"
"$fixture" "$work/grid.mcap" 7 4
check "$work/grid.mcap" --grid-formula 7,4
echo "all MCAP checks passed"
