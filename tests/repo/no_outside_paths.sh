#!/usr/bin/env bash
# A clone must stand on its own: no tracked file may name the team's workspace beside the
# repository, and every dataset the tests read must be tracked.
#   tests/repo/no_outside_paths.sh SOURCE_DIR
set -euo pipefail
cd "$1"
if ! git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  echo "not a git checkout: nothing to check"; exit 0
fi
word="sha""red"  # spelled in two parts so that this file does not match itself
if git grep -n -I -e "\.\./${word}" -e "${word}/spec" -e "${word}/design" -e "${word}/datasets" -e "${word}/seed"; then
  echo "FAIL: the files above name a path outside the repository" >&2
  exit 1
fi
for f in ori_entrance_stairs_06.pcd drc_tilted_steps.pcd drc_cinder_blocks_close.pcd \
         quadruped_grid_stairs.pcd kinect_stairs_0000.pcd kinect_stairs_0000_imu.txt freiburg_geb079.bt; do
  git ls-files --error-unmatch "datasets/real/$f" >/dev/null || { echo "FAIL: datasets/real/$f is not tracked" >&2; exit 1; }
done
echo "ok: no outside path named; every dataset tracked"
