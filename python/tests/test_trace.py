"""Hits of every structure against a float64 numpy brute force, against the
C library's own `sgrt trace`, closest and any hit, with counters."""
import os
import struct
import subprocess

import numpy as np
import pytest

import sgrt
from conftest import brute_force, random_rays, tier_accels

ACCELS = sgrt.accels()
# Every structure in the full tier (SGRT_TEST_TIER=full); bvh, brute and
# embree in the default tier (conftest.tier_accels).
TIER_ACCELS = tier_accels(ACCELS)


def grid_and_sphere():
    """A scene from arrays: a 6x6 quad grid (shared edges and vertices) and an
    icosphere-like UV sphere above it."""
    n = 6
    xs, zs = np.meshgrid(np.linspace(-1, 1, n + 1), np.linspace(-1, 1, n + 1))
    gv = np.stack([xs.ravel(), np.zeros(xs.size), zs.ravel()], axis=1)
    tris = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = i * (n + 1) + j, i * (n + 1) + j + 1, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1
            tris += [(a, b, d), (a, d, c)]
    th, ph = np.meshgrid(np.linspace(0.1, np.pi - 0.1, 6), np.linspace(0, 2 * np.pi, 9)[:-1], indexing="ij")
    sv = np.stack([0.5 * np.sin(th) * np.cos(ph), 0.6 + 0.5 * np.cos(th), 0.5 * np.sin(th) * np.sin(ph)],
                  axis=-1).reshape(-1, 3)
    base = len(gv)
    for i in range(5):
        for j in range(8):
            a, b = base + i * 8 + j, base + i * 8 + (j + 1) % 8
            c, d = a + 8, b + 8
            tris += [(a, b, d), (a, d, c)]
    return np.vstack([gv, sv]).astype(np.float32), np.array(tris, dtype=np.int64)


@pytest.fixture(scope="module", params=["cornell", "random:150", "arrays"])
def scene(request):
    if request.param == "arrays":
        v, t = grid_and_sphere()
        return sgrt.Scene.from_arrays(v, t)
    return sgrt.Scene.builtin(request.param)


def rays_for(scene):
    o1, d1 = scene.camera_rays(16, 12)
    o2, d2, tmin2, tmax2 = random_rays(scene, 160, 7)
    o = np.vstack([o1, o2])
    d = np.vstack([d1, d2])
    tmin = np.concatenate([np.zeros(len(o1), np.float32), tmin2])
    tmax = np.concatenate([np.full(len(o1), np.inf, np.float32), tmax2])
    return o, d, tmin, tmax


@pytest.mark.parametrize("accel_name", TIER_ACCELS)
def test_closest_hit_matches_numpy(device_ok, scene, accel_name):
    o, d, tmin, tmax = rays_for(scene)
    v, t = scene.mesh()
    accel = sgrt.Accel(scene, accel_name)
    h = accel.trace(o, d, tmin, tmax)
    assert h.t.dtype == np.float32 and h.prim.dtype == np.uint32 and len(h.t) == len(o)
    eps = 1e-4
    t_lo, _, tt_loose, u_np, v_np = brute_force(v, t, o, d, tmin, tmax, eps)
    t_hi, _, _, _, _ = brute_force(v, t, o, d, tmin, tmax, -eps)
    hit = h.prim != sgrt.NO_HIT
    assert hit.sum() >= 10  # the comparison means something
    # a miss: no robust hit; a hit: no robust hit nearer, no hit at all farther
    assert np.all(np.isinf(t_hi[~hit])), "missed rays that surely hit"
    assert np.all(np.isinf(h.t[~hit]) & (h.t[~hit] > 0))
    tol = 1e-4 * np.maximum(1.0, np.abs(h.t[hit]))
    assert np.all(h.t[hit] >= t_lo[hit] - tol)
    assert np.all(h.t[hit] <= t_hi[hit] + tol)
    rows = np.nonzero(hit)[0]
    p = h.prim[hit].astype(np.int64)
    assert np.all(p < len(t))
    np.testing.assert_allclose(tt_loose[rows, p], h.t[hit], rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(u_np[rows, p], h.u[hit], atol=1e-3)
    np.testing.assert_allclose(v_np[rows, p], h.v[hit], atol=1e-3)


@pytest.mark.parametrize("accel_name", TIER_ACCELS)
def test_any_hit_matches_numpy(device_ok, scene, accel_name):
    if scene.name == "builtin:random:150":
        pytest.skip("any hit on two of the scenes: each scene and structure is a kernel build")
    o, d, tmin, tmax = rays_for(scene)
    v, t = scene.mesh()
    h = sgrt.Accel(scene, accel_name).trace(o, d, tmin, tmax, occluded=True)
    t_lo, _, _, _, _ = brute_force(v, t, o, d, tmin, tmax, 1e-4)
    t_hi, _, _, _, _ = brute_force(v, t, o, d, tmin, tmax, -1e-4)
    hit = h.prim != sgrt.NO_HIT
    assert np.all(np.isfinite(t_lo[hit])), "an occlusion where no triangle is"
    assert np.all(hit[np.isfinite(t_hi)]), "no occlusion where a triangle surely is"


def write_rays(path, rays):
    with open(path, "wb") as f:
        f.write(b"SGRAYS1\0" + struct.pack("<II", len(rays), 0))
        f.write(rays.astype("<f4").tobytes())


def read_hits(path):
    data = open(path, "rb").read()
    assert data[:8] == b"SGHITS1\0"
    n, _ = struct.unpack("<II", data[8:16])
    return np.frombuffer(data[16:], dtype="<f4").reshape(n, 4)


@pytest.mark.parametrize("accel_name", TIER_ACCELS)
@pytest.mark.parametrize("occluded", [False, True])
def test_same_hits_as_the_command(device_ok, cli, tmp_path, accel_name, occluded):
    """The package and `sgrt trace` (the C library through the command) give
    the same records, bit for bit."""
    scene = sgrt.Scene.builtin("cornell")
    o, d, tmin, tmax = rays_for(scene)
    rays = sgrt.pack_rays(o, d, tmin, tmax)
    write_rays(tmp_path / "r.rays", rays)
    cmd = [cli, "trace", "--builtin", "cornell", "--accel", accel_name, "--rays", str(tmp_path / "r.rays"),
           "--hits", str(tmp_path / "r.hits")] + (["--occluded"] if occluded else [])
    subprocess.run(cmd, check=True, capture_output=True)
    ref = read_hits(tmp_path / "r.hits")
    h = sgrt.Accel(scene, accel_name).trace(rays=rays, occluded=occluded)
    got = np.stack([h.t, h.prim.view(np.float32), h.u, h.v], axis=1)
    assert got.view(np.uint32).tolist() == ref.view(np.uint32).tolist()


def test_default_is_bvh_and_counters(device_ok):
    scene = sgrt.Scene.builtin("cornell")
    assert sgrt.default_accel() == "bvh" and ACCELS[0] == "bvh"
    accel = sgrt.Accel(scene)
    assert accel.type == "bvh"
    o, d = scene.camera_rays(16, 16)
    plain = accel.trace(o, d)
    assert plain.counters is None and plain.kernel_seconds > 0
    h = accel.trace(o, d, counters=True)
    assert h.counters.dtype == sgrt.COUNTER_DTYPE and len(h.counters) == len(o)
    assert h.counters["pit"].sum() > 0 and h.counters["tin"].sum() > 0 and h.counters["node_bytes"].sum() > 0
    np.testing.assert_array_equal(h.prim, plain.prim)
    t, prim, u, v = h  # unpacks as four arrays
    assert t is h.t and prim is h.prim
    # page-aligned rays (pack_rays) are used in place, others copied: same hits
    rays = sgrt.pack_rays(o, d)
    assert rays.ctypes.data % 4096 == 0
    unaligned = np.empty((len(rays) * 8 + 1,), np.float32)[1:].reshape(-1, 8)
    unaligned[:] = rays
    np.testing.assert_array_equal(accel.trace(rays=unaligned).prim, plain.prim)
    np.testing.assert_array_equal(accel.trace(rays=rays).t, plain.t)


def test_single_origin_and_scalar_tmax(device_ok):
    scene = sgrt.Scene.builtin("cornell")
    accel = sgrt.Accel(scene, "kd")
    info = scene.info()
    d = np.array([[0, 0, 1]] * 3, dtype=np.float32)
    h = accel.trace(info["camera"]["eye"], d, tmax=1.0)
    assert np.all(h.prim == sgrt.NO_HIT)  # nothing within 1 unit of the eye
    h = accel.trace(info["camera"]["eye"], d)
    assert np.all(h.prim != sgrt.NO_HIT)
