"""The footholds Python module against the CLI: the same inputs give the same documents.

Run by ctest (python.pytest) with PYTHONPATH at the built module and FOOTHOLDS_CLI,
FOOTHOLDS_DATASETS set.
"""
import json
import os
import subprocess
import tempfile
import threading

import numpy as np
import pytest

import footholds

CLI = os.environ["FOOTHOLDS_CLI"]
DATA = os.environ["FOOTHOLDS_DATASETS"]
STAIRS = os.path.join(DATA, "real", "ori_entrance_stairs_06.pcd")
STAIRS_STATE = dict(com=[1.6, 0.85, 1.5], vel=[1.2, 0.0, 0.0], sensor_origin=[-0.029, -0.006, 0.988])


def cli(*args):
    subprocess.run([CLI, *args], check=True, capture_output=True, text=True)


def vec(v):
    return ",".join(repr(float(x)) for x in v)


def without(doc, *keys):
    return {k: v for k, v in doc.items() if k not in keys}


@pytest.mark.parametrize("method", ["exact", "shooting"])
def test_capture_is_the_cli_document(method, tmp_path):
    path = os.path.join(DATA, "capture", "fig9_uneven.json")
    with open(path) as f:
        problem = json.load(f)
    out = tmp_path / "capture.json"
    cli("capture", path, "--method", method, "--out", str(out), "-q")
    got = footholds.capture(problem, method=method)
    assert got == json.loads(out.read_text())
    assert got["schema"] == "footholds.capture/1"
    assert got["summary"]["feasible"] > 0


def test_capture_with_a_target_and_a_curvature(tmp_path):
    path = os.path.join(DATA, "capture", "fig9_uneven.json")
    with open(path) as f:
        problem = json.load(f)
    out = tmp_path / "capture.json"
    cli("capture", path, "--curvature", "0.2", "--out", str(out), "-q")
    assert footholds.capture(problem, curvature=0.2) == json.loads(out.read_text())


def test_a_numpy_cloud_runs_as_the_same_cloud_from_a_pcd(tmp_path):
    points = footholds.load_cloud(STAIRS)
    assert points.dtype == np.float32 and points.ndim == 2 and points.shape[1] == 3
    out = tmp_path / "run"
    cli("run", STAIRS, "--com", vec(STAIRS_STATE["com"]), "--vel", vec(STAIRS_STATE["vel"]),
        "--sensor-origin", vec(STAIRS_STATE["sensor_origin"]), "--no-images", "--out", str(out), "-q")
    want = json.loads((out / "footholds.json").read_text())
    got = footholds.run(points, STAIRS_STATE["com"], STAIRS_STATE["vel"],
                        sensor_origin=STAIRS_STATE["sensor_origin"])
    assert got["schema"] == "footholds.map/1"
    # The input section names the file (or <numpy>); the timings differ run to run.
    assert without(got, "input", "timings_ms") == without(want, "input", "timings_ms")
    assert got["input"]["points"] == want["input"]["points"] == len(points)
    assert got["input"]["points_used"] == want["input"]["points_used"]
    assert sum(c["feasible"] for c in got["capture"]["candidates"]) > 0


def test_a_swing_is_the_cli_swing(tmp_path):
    points = footholds.load_cloud(STAIRS)
    out = tmp_path / "run"
    stance = [1.6, 0.85, 0.6]
    cli("run", STAIRS, "--com", vec(STAIRS_STATE["com"]), "--vel", vec(STAIRS_STATE["vel"]),
        "--sensor-origin", vec(STAIRS_STATE["sensor_origin"]), "--swing-max-speed", "3",
        "--swing-min-time", "0.2", "--stance", vec(stance), "--no-images", "--out", str(out), "-q")
    want = json.loads((out / "footholds.json").read_text())
    got = footholds.run(points, STAIRS_STATE["com"], STAIRS_STATE["vel"],
                        sensor_origin=STAIRS_STATE["sensor_origin"],
                        config={"swing": {"max_speed": 3, "min_time": 0.2}}, stance=stance)
    assert got["capture"]["swing"] == want["capture"]["swing"]
    assert got["capture"]["candidates"] == want["capture"]["candidates"]
    assert all(c["swing_time"] > 0.2 for c in got["capture"]["candidates"])
    with pytest.raises(ValueError):
        footholds.run(points, STAIRS_STATE["com"], STAIRS_STATE["vel"],
                      config={"swing": {"time": 0.3, "max_speed": 2}})


def test_config_as_a_dict_or_a_file(tmp_path):
    points = footholds.load_cloud(STAIRS)
    cfg = {"terrain": {"tolerance": 0.03}, "capture": {"resolution": 0.02}}
    path = tmp_path / "cfg.yaml"
    path.write_text(json.dumps(cfg))
    a = footholds.run(points, STAIRS_STATE["com"], STAIRS_STATE["vel"], config=cfg)
    b = footholds.run(points, STAIRS_STATE["com"], STAIRS_STATE["vel"], config=str(path))
    assert a["terrain_stats"]["tolerance"] == 0.03
    assert without(a, "timings_ms") == without(b, "timings_ms")
    with pytest.raises(ValueError, match="terrain.toleranc"):
        footholds.run(points, STAIRS_STATE["com"], STAIRS_STATE["vel"], config={"terrain": {"toleranc": 1}})


def test_atlas_is_the_cli_document(tmp_path):
    points = footholds.load_cloud(STAIRS)
    out = tmp_path / "atlas"
    cli("atlas", STAIRS, "--com", vec(STAIRS_STATE["com"]), "--speeds", "0.8:1.6:0.8",
        "--directions", "8", "--sensor-origin", vec(STAIRS_STATE["sensor_origin"]), "--no-images",
        "--out", str(out), "-q")
    want = json.loads((out / "atlas.json").read_text())
    got = footholds.atlas(points, STAIRS_STATE["com"], [0.8, 1.6], directions=8,
                          sensor_origin=STAIRS_STATE["sensor_origin"])
    assert got["schema"] == want["schema"]
    assert without(got, "input", "timings_ms", "files") == without(want, "input", "timings_ms", "files")


def test_atlas_in_steps_gives_a_planner_the_first_steps_of_every_push(tmp_path):
    # With capture.max_steps (and a swing), the module's atlas is the CLI's --max-steps atlas:
    # every push's least steps and its first footholds by the steps they need.
    points = footholds.load_cloud(STAIRS)
    out = tmp_path / "atlas"
    cli("atlas", STAIRS, "--com", vec(STAIRS_STATE["com"]), "--speeds", "1.0:1.5:0.5",
        "--directions", "4", "--sensor-origin", vec(STAIRS_STATE["sensor_origin"]), "--no-images",
        "--swing-time", "0.25", "--max-steps", "2", "--out", str(out), "-q")
    want = json.loads((out / "atlas.json").read_text())
    got = footholds.atlas(points, STAIRS_STATE["com"], [1.0, 1.5], directions=4,
                          sensor_origin=STAIRS_STATE["sensor_origin"],
                          config={"capture": {"max_steps": 2}, "swing": {"time": 0.25}})
    assert without(got, "input", "timings_ms", "files") == without(want, "input", "timings_ms", "files")
    two = 0
    for push in got["pushes"]:
        steps = [c["steps"] for c in push["candidates"] if c["steps"] is not None]
        assert push["summary"]["min_steps"] == (min(steps) if steps else None)
        for n, runs in push["first_steps"].items():
            assert sum(r["candidates"] for r in runs) == steps.count(int(n))
        two += len(push["first_steps"]["2"])
    assert two > 0


def test_a_recording_message_loads_as_its_pcd():
    pcd = footholds.load_cloud(os.path.join(DATA, "ros2", "walk_cloud0.pcd"))
    for rec in ["walk_zstd.mcap", "walk_db3", "walk_lz4.mcap"]:
        msg = footholds.load_cloud(os.path.join(DATA, "ros2", rec), topic="/camera/points", message=0)
        assert np.array_equal(msg, pcd), rec
    later = footholds.load_cloud(os.path.join(DATA, "ros2", "walk_zstd.mcap"), topic="/camera/points",
                                 time=0.7)
    assert later.shape == pcd.shape and not np.array_equal(later, pcd)


def test_bad_input_is_a_clear_exception(tmp_path):
    with pytest.raises(footholds.InputError, match="no such file|No such file"):
        footholds.load_cloud(str(tmp_path / "missing.pcd"))
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        footholds.run(np.zeros((10, 2)), [0, 0, 1], [1, 0, 0])
    with pytest.raises(footholds.InputError, match="empty"):
        footholds.run(np.zeros((0, 3)), [0, 0, 1], [1, 0, 0])
    with pytest.raises(ValueError, match="horizontal velocity is zero"):
        footholds.run(np.zeros((10, 3)), [0, 0, 1], [0, 0, 0])
    with pytest.raises(ValueError, match="three finite numbers"):
        footholds.run(np.zeros((10, 3)), [0, 0, float("nan")], [1, 0, 0])
    with pytest.raises(footholds.InputError):
        footholds.capture({"terrain": "not a terrain"})
    # What JSON cannot hold is a ValueError naming the argument, as every bad argument.
    with open(os.path.join(DATA, "capture", "fig9_uneven.json")) as f:
        problem = json.load(f)
    for bad in ({1, 2}, np.float32(0.01)):
        with pytest.raises(ValueError, match="problem is not a JSON document"):
            footholds.capture(dict(problem, resolution=bad))
        with pytest.raises(ValueError, match="config is not a JSON document"):
            footholds.run(np.zeros((10, 3)), [0, 0, 1], [1, 0, 0], config={"terrain": {"tolerance": bad}})
    deep = {}
    for _ in range(100000):
        deep = {"a": deep}
    with pytest.raises(ValueError, match="nested too deep"):
        footholds.run(np.zeros((10, 3)), [0, 0, 1], [1, 0, 0], config=deep)
    with pytest.raises(ValueError, match="time must be a finite"):
        footholds.load_cloud(os.path.join(DATA, "ros2", "walk_zstd.mcap"), topic="/camera/points",
                             time=float("nan"))


def test_every_entry_point_raises_the_documented_class_for_each_kind_of_bad_argument():
    """INTERFACES.md: a wrong type is TypeError, a wrong value ValueError, a bad file or
    recording footholds.InputError."""
    pts = np.zeros((10, 3))
    with open(os.path.join(DATA, "capture", "fig9_uneven.json")) as f:
        problem = json.load(f)
    mcap = os.path.join(DATA, "ros2", "walk_zstd.mcap")
    cases = [
        # capture
        (TypeError, lambda: footholds.capture([1, 2])),
        (TypeError, lambda: footholds.capture(problem, target="x")),
        (ValueError, lambda: footholds.capture(problem, method="euler")),
        (ValueError, lambda: footholds.capture(problem, curvature=float("nan"))),
        (ValueError, lambda: footholds.capture(dict(problem, resolution=-1))),
        (ValueError, lambda: footholds.capture(dict(problem, resolution={1}))),
        (footholds.InputError, lambda: footholds.capture(dict(problem, state="x"))),
        # run
        (TypeError, lambda: footholds.run("abc", [0, 0, 1], [1, 0, 0])),
        (ValueError, lambda: footholds.run(pts, "abc", [1, 0, 0])),
        (ValueError, lambda: footholds.run(pts, [0, 1], [1, 0, 0])),
        (ValueError, lambda: footholds.run(pts, [0, 0, 1], [1, 0, 0], config=5)),
        (ValueError, lambda: footholds.run(pts, [0, 0, 1], [1, 0, 0], direction=(0, 0))),
        (ValueError, lambda: footholds.run(pts, [0, 0, 1], [1, 0, 0], stance=[1, 2])),
        (ValueError, lambda: footholds.run(pts, [0, 0, 1], [1, 0, 0], config={"swing": {"time": -1}})),
        (footholds.InputError, lambda: footholds.run(pts, [0, 0, 1], [1, 0, 0], config="/no/such.yaml")),
        (footholds.InputError, lambda: footholds.run(np.full((10, 3), np.nan), [0, 0, 1], [1, 0, 0])),
        # atlas
        (TypeError, lambda: footholds.atlas(pts, [0, 0, 1], "fast")),
        (ValueError, lambda: footholds.atlas(pts, [0, 0, 1], [])),
        (ValueError, lambda: footholds.atlas(pts, [0, 0, 1], [float("nan")])),
        (ValueError, lambda: footholds.atlas(pts, [0, 0, 1], [1.0], directions=0)),
        # load_cloud
        (TypeError, lambda: footholds.load_cloud(5)),
        (TypeError, lambda: footholds.load_cloud(mcap, topic="/camera/points", message=-1)),
        (ValueError, lambda: footholds.load_cloud(mcap, topic="/camera/points", time=float("inf"))),
        (footholds.InputError, lambda: footholds.load_cloud("/no/such.pcd")),
        (footholds.InputError, lambda: footholds.load_cloud(mcap, topic="/nope")),
    ]
    for i, (cls, call) in enumerate(cases):
        with pytest.raises(Exception) as info:
            call()
        assert type(info.value) is cls or (cls is not footholds.InputError and isinstance(info.value, cls)
                                           and not isinstance(info.value, footholds.InputError)), \
            (i, cls, type(info.value), str(info.value))


def test_the_gil_is_released_while_a_run_works():
    points = footholds.load_cloud(STAIRS)
    done = threading.Event()
    ticks = 0

    def work():
        for _ in range(3):
            footholds.run(points, STAIRS_STATE["com"], STAIRS_STATE["vel"],
                          sensor_origin=STAIRS_STATE["sensor_origin"])
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():  # this thread runs Python while the other is in footholds
        ticks += 1
    t.join()
    # Holding the GIL, the run would leave this loop a few switch intervals at most.
    assert ticks > 100000


def test_images_are_pngs_pil_and_the_map_agree_on(tmp_path):
    """A run's and an atlas's images decode with PIL (Debian's python3-pil, a reader of its
    own) to the sizes footholds.json states, with the red footholds where the map puts them."""
    from PIL import Image

    out = tmp_path / "run"
    s = STAIRS_STATE
    cli("run", STAIRS, "--com", vec(s["com"]), "--vel", vec(s["vel"]), "--sensor-origin",
        vec(s["sensor_origin"]), "-q", "--out", str(out))
    doc = json.loads((out / "footholds.json").read_text())
    for key, name in (("side_view", "report.png"), ("top_view", "topdown.png")):
        img = Image.open(out / name)
        img.load()
        assert img.format == "PNG"
        assert img.mode == "RGB"
        assert img.size == (doc["report"][key]["width"], doc["report"][key]["height"])
    top = np.asarray(Image.open(out / "topdown.png").convert("RGB")).astype(int)
    view = doc["report"]["top_view"]
    k, (u0, v0) = view["px_per_m"], view["origin_px"]
    red = 0
    for c in doc["capture"]["candidates"]:
        if not c["feasible"]:
            continue
        u, v = int(round(u0 + k * c["world"][0])), int(round(v0 - k * c["world"][1]))
        r, g, b = top[v, u]
        red += r > 150 and g < 100 and b < 100
    assert red >= 1
    atlas = tmp_path / "atlas"
    cli("atlas", STAIRS, "--com", vec(s["com"]), "--speeds", "0.6:1.2:0.6", "--directions", "4",
        "--sensor-origin", vec(s["sensor_origin"]), "-q", "--out", str(atlas))
    raster = json.loads((atlas / "raster.json").read_text())
    for layer in raster["layers"].values():
        img = Image.open(atlas / layer["file"])
        img.load()
        assert img.size == (raster["width"], raster["height"])
        assert img.mode in ("I;16", "I;16B", "I")
