"""Scenes, structure figures, devices, rendering and every error path."""
import math
import os
import subprocess

import numpy as np
import pytest

import sgrt


def test_scenes_and_info():
    assert "cornell" in sgrt.builtin_scenes()
    s = sgrt.Scene.builtin("cornell")
    i = s.info()
    assert i["triangles"] == 32 and i["emissive"] == 2 and (i["width"], i["height"]) == (512, 512)
    v, t = s.mesh()
    assert v.shape == (i["vertices"], 3) and t.shape == (32, 3)
    s2 = sgrt.Scene.from_arrays(v, t)
    np.testing.assert_array_equal(s2.mesh()[1], t)
    assert s2.info()["point_lights"] == 1  # framed like a bare mesh
    s.set_camera(eye=(1, 2, 3), fov=30)
    cam = s.info()["camera"]
    assert cam["eye"] == (1, 2, 3) and cam["fov"] == 30 and cam["look_at"] == i["camera"]["look_at"]
    s.set_size(64, 32)
    assert (s.info()["width"], s.info()["height"]) == (64, 32)


def test_load_files(tmp_path):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n")
    s = sgrt.Scene.load(tmp_path / "m.obj")
    assert s.info()["triangles"] == 2
    (tmp_path / "s.json").write_text('{"mesh": "m.obj", "camera": {"eye": [0.5, 0.5, 3], '
                                     '"look_at": [0.5, 0.5, 0]}, "width": 8, "height": 4}')
    s = sgrt.Scene.load(str(tmp_path / "s.json"), subdivide=2)
    i = s.info()
    assert i["triangles"] == 8 and i["width"] == 8 and i["camera"]["eye"] == (0.5, 0.5, 3)


@pytest.mark.parametrize("name", sgrt.accels())
def test_accel_info_matches_the_command(cli, name):
    a = sgrt.Accel(sgrt.Scene.builtin("teapot-in-stadium"), name)
    i = a.info()
    assert i["accel"] == name
    out = subprocess.run([cli, "info", "--builtin", "teapot-in-stadium", "--accel", name], check=True,
                         capture_output=True, text=True).stdout
    p = i["params"]
    if name != "embree":
        assert "res %u, depth %u, leaf %u" % (p["res"], p["depth"], p["leaf"]) in out
        assert "memory           %d bytes" % i["memory_bytes"] in out
        assert "nodes            %d (%d inner, %d leaves)" % (i["nodes"], i["inner"], i["leaves"]) in out


def test_accel_parameters_as_the_command():
    s = sgrt.Scene.builtin("teapot-in-stadium")
    assert sgrt.Accel(s, "sg-sah").info()["params"]["res"] == 16  # the seed's default, as on the CLI
    i = sgrt.Accel(s, "sg", res=4, depth=3).info()
    assert (i["params"]["res"], i["params"]["depth"]) == (4, 3)
    assert sgrt.Accel(s, "bvh", split=0).info()["bytes_indices"] == 0  # --split 0: none
    assert sgrt.Accel(s, "bvh", split=1).info()["bytes_indices"] > 0  # spatial splits copy triangles


def test_devices(device_ok):
    devs = sgrt.devices()
    assert devs and all(isinstance(d, str) for d in devs)
    ctx = sgrt.Context(0)
    assert ctx.device
    s = sgrt.Scene.builtin("cornell")
    o, d = s.camera_rays(4, 4)
    sgrt.Accel(s, device="0").trace(o, d)
    sgrt.Accel(s, context=ctx).trace(o, d)


def test_render_raycast_matches_the_command(device_ok, cli, tmp_path):
    s = sgrt.Scene.builtin("cornell")
    s.set_size(48, 32)
    img = sgrt.render(s)
    assert img.shape == (32, 48, 4) and img.dtype == np.float32 and np.all(np.isfinite(img))
    subprocess.run([cli, "render", "--builtin", "cornell", "--width", "48", "--height", "32", "-o",
                    str(tmp_path / "c.exr")], check=True, capture_output=True)
    np.testing.assert_array_equal(sgrt.read_exr(tmp_path / "c.exr"), img)


def test_render_pathtrace_with_reference(device_ok, tmp_path):
    s = sgrt.Scene.builtin("cornell")
    s.set_size(32, 32)
    ref = sgrt.render(s, accel="kd", mode="pathtrace", spp=16, seed=9)
    assert ref.shape == (32, 32, 4) and np.all(np.isfinite(ref)) and ref[..., :3].mean() > 0.05
    img, rows = sgrt.render(s, accel=sgrt.Accel(s, "sg-sah"), mode="pathtrace", spp=6, pass_spp=2, reference=ref)
    assert rows.dtype == sgrt.ERROR_ROW_DTYPE and len(rows) == 3
    assert rows["spp"].tolist() == [2, 4, 6] and rows["pass"].tolist() == [1, 2, 3]
    assert np.all(np.diff(rows["elapsed_s"]) > 0) and np.all(rows["rmse"] > 0)
    d = img[..., :3].astype(np.float64) - ref[..., :3]
    assert math.isclose(rows["rmse"][-1], math.sqrt((d * d).mean()), rel_tol=1e-3)
    sgrt.write_exr(img, tmp_path / "p.exr")
    sgrt.write_png(img, tmp_path / "p.png")
    np.testing.assert_array_equal(sgrt.read_exr(tmp_path / "p.exr"), img)
    _, rows = sgrt.render(s, mode="pathtrace", spp=2, reference=str(tmp_path / "p.exr"))
    assert len(rows) == 2


# ---- errors: the library's message, never a crash --------------------------------

def raises(status, needle, fn, *a, **k):
    with pytest.raises(sgrt.Error) as e:
        fn(*a, **k)
    assert e.value.status_name == status, str(e.value)
    assert needle in str(e.value)
    return e.value


def test_errors_files(tmp_path):
    raises("SGRT_ERR_IO", "/nonexistent/scene.obj", sgrt.Scene.load, "/nonexistent/scene.obj")
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")
    raises("SGRT_ERR_PARSE", "bad.obj:4", sgrt.Scene.load, tmp_path / "bad.obj")
    (tmp_path / "bad.json").write_text('{"mesh": ')
    raises("SGRT_ERR_PARSE", "bad.json", sgrt.Scene.load, tmp_path / "bad.json")
    raises("SGRT_ERR_UNSUPPORTED", "unknown scene format", sgrt.Scene.load, tmp_path / "x.txt")
    raises("SGRT_ERR_IO", "nope.exr", sgrt.read_exr, tmp_path / "nope.exr")
    raises("SGRT_ERR_INVALID_ARGUMENT", "nope", sgrt.Scene.builtin, "nope")


def test_errors_parameters():
    s = sgrt.Scene.builtin("cornell")
    raises("SGRT_ERR_INVALID_ARGUMENT", "unknown accel 'octree'", sgrt.Accel, s, "octree")
    raises("SGRT_ERR_INVALID_ARGUMENT", "resolution 1 out of range 2..32", sgrt.Accel, s, "sg-sah", res=1)
    with pytest.raises(ValueError, match="res: 0"):
        sgrt.Accel(s, "sg", res=0)
    with pytest.raises(ValueError, match="cost_t"):
        sgrt.Accel(s, "kd", cost_t=-1)
    with pytest.raises(TypeError, match="resolution"):
        sgrt.Accel(s, "sg", resolution=4)
    raises("SGRT_ERR_INVALID_ARGUMENT", "eye equals look_at", s.set_camera, eye=(1, 1, 1), look=(1, 1, 1))
    raises("SGRT_ERR_INVALID_ARGUMENT", "parallel", s.set_camera, up=(0, 0, 1))
    assert s.info()["camera"]["up"] == (0, 1, 0)  # a refused camera changes nothing
    with pytest.raises(ValueError, match="fov"):
        s.set_camera(fov=180)
    with pytest.raises(ValueError, match="eye"):
        s.set_camera(eye=(1, 2))


def test_errors_arrays(device_ok):
    v = np.zeros((3, 3), np.float32)
    raises("SGRT_ERR_PARSE", "vertex index 5 out of range (3 vertices)", sgrt.Scene.from_arrays, v, [[0, 1, 5]])
    raises("SGRT_ERR_PARSE", "non-finite", sgrt.Scene.from_arrays, [[0, 0, 0], [1, 0, 0], [0, np.nan, 0]],
           [[0, 1, 2]])
    with pytest.raises(ValueError, match="out of range"):
        sgrt.Scene.from_arrays(v, [[0, -1, 2]])
    with pytest.raises(ValueError, match="vertices"):
        sgrt.Scene.from_arrays(np.zeros((3, 2)), [[0, 1, 2]])
    s = sgrt.Scene.builtin("cornell")
    a = sgrt.Accel(s)
    with pytest.raises(ValueError, match="directions"):
        a.trace(np.zeros((4, 3)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="origins"):
        a.trace(np.zeros((3, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="tmax"):
        a.trace(np.zeros((4, 3)), np.ones((4, 3)), tmax=np.ones(3))
    with pytest.raises(ValueError, match="rays"):
        a.trace(rays=np.zeros((4, 7), np.float32))
    h = a.trace(np.zeros((0, 3)), np.zeros((0, 3)))
    assert len(h.t) == 0
    raises("SGRT_ERR_UNSUPPORTED", "no traversal counters", sgrt.Accel(s, "embree").trace, np.zeros((1, 3)),
           np.ones((1, 3)), counters=True) if "embree" in sgrt.accels() else None


def test_errors_devices_and_render(device_ok):
    raises("SGRT_ERR_NO_DEVICE", "matches none", sgrt.Context, "no-such-device")
    raises("SGRT_ERR_NO_DEVICE", "only", sgrt.Context, 99)
    s = sgrt.Scene.builtin("cornell")
    e = raises("SGRT_ERR_NO_DEVICE", "no-such-device", sgrt.Accel(s, device="no-such-device").trace,
               np.zeros((1, 3)), np.ones((1, 3)))
    assert isinstance(e, RuntimeError)
    s.set_size(16, 16)
    raises("SGRT_ERR_INVALID_ARGUMENT", "reference image is 8x8, the render is 16x16", sgrt.render, s,
           mode="pathtrace", spp=1, reference=np.zeros((8, 8, 4)))
    with pytest.raises(ValueError, match="mode"):
        sgrt.render(s, mode="whitted")
    with pytest.raises(ValueError, match="spp"):
        sgrt.render(s, mode="pathtrace", spp=0)
    with pytest.raises(ValueError, match="another scene"):
        sgrt.render(s, accel=sgrt.Accel(sgrt.Scene.builtin("cornell")))
