#!/usr/bin/env python3
"""Start-up cost of the footholds binary, as ratios to a trivial C++ program timed in the same
run (these machines are shared and noisy: only the ratios are comparable between runs).

  tools/startup_benchmark.py [--build BUILD] [--reps N]

Rows: `--version`, `--help` and `capture` (the commands that read no cloud: they load no PCL,
VTK, Qt, OpenCV or OctoMap), then `run` on the bundled stairs without images, whose start-up
overhead is its wall time minus the pipeline's own total (footholds.json `timings_ms`). Each
figure is the median of N runs. Targets (docs/ARCHITECTURE.md, "Start-up"): the cloud-free
commands within 10x the trivial program; run's overhead under 30 ms.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def wall(cmd, reps):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        times.append(time.perf_counter() - t0)
        if r.returncode != 0:
            sys.exit(f"startup_benchmark: {' '.join(cmd)} failed ({r.returncode}): "
                     f"{r.stderr.decode().strip()}")
    return statistics.median(times) * 1e3


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--reps", type=int, default=21)
    a = ap.parse_args()
    exe = os.path.join(a.build, "tools", "footholds")
    base = os.path.join(a.build, "tools", "startup_baseline")
    for f in (exe, base):
        if not os.access(f, os.X_OK):
            sys.exit(f"startup_benchmark: {f} not found (build with FOOTHOLDS_BUILD_BENCHMARKS=ON)")
    sample = os.path.join(ROOT, "datasets", "capture", "fig9_uneven.json")
    stairs = os.path.join(ROOT, "datasets", "real", "ori_entrance_stairs_06.pcd")
    with tempfile.TemporaryDirectory(prefix="footholds_startup_") as tmp:
        t0 = wall([base], a.reps)
        print(f"trivial C++ program: {t0:.2f} ms (the baseline)")
        print(f"{'command':<28}{'wall [ms]':>10}{'x baseline':>12}")
        for name, cmd in [("--version", [exe, "--version"]), ("--help", [exe, "--help"]),
                          ("capture fig9_uneven.json", [exe, "capture", sample, "--out",
                                                        os.path.join(tmp, "c.json"), "-q"])]:
            t = wall(cmd, a.reps)
            print(f"{name:<28}{t:>10.2f}{t / t0:>12.1f}")
        overheads, walls = [], []
        out = os.path.join(tmp, "run")
        cmd = [exe, "run", stairs, "--com", "1.6,0.85,1.5", "--vel", "1.2,0,0", "--sensor-origin",
               "-0.029,-0.006,0.988", "--no-images", "-q", "--out", out]
        for _ in range(max(3, a.reps // 3)):
            w = wall(cmd, 1)
            with open(os.path.join(out, "footholds.json")) as f:
                total = sum(json.load(f)["timings_ms"].values())
            walls.append(w)
            overheads.append(w - total)
        w, o = statistics.median(walls), statistics.median(overheads)
        print(f"{'run stairs --no-images':<28}{w:>10.2f}{w / t0:>12.1f}")
        print(f"  start-up overhead (wall - pipeline total): {o:.2f} ms = {o / t0:.1f}x baseline"
              f" ({o - t0:.2f} ms beyond the trivial program's own start)")


if __name__ == "__main__":
    main()
