import os
import shutil

import numpy as np
import pytest

import sgrt


def cli_path():
    """The sgrt command of the build that made this package (scripts/test.sh
    sets SGRT_CLI), else one on PATH; None skips the comparisons with it."""
    p = os.environ.get("SGRT_CLI")
    if p and os.access(p, os.X_OK):
        return p
    return shutil.which("sgrt")


@pytest.fixture(scope="session")
def cli():
    p = cli_path()
    if not p:
        pytest.skip("no sgrt command (set SGRT_CLI=build/sgrt)")
    return p


def full_tier():
    """SGRT_TEST_TIER=full (.ci/run): every case (README "Tests")."""
    return os.environ.get("SGRT_TEST_TIER") == "full"


def tier_accels(names):
    """The structures a per-structure comparison runs on: every one in the
    full tier; in the default tier the default (bvh), the brute force and
    Embree (no kernel), whose programs the C tests and the command share.
    The package passes every structure through the same calls; the
    structures themselves are the C conformance suite's rows."""
    if full_tier():
        return list(names)
    return [n for n in names if n in ("bvh", "brute", "embree")]


@pytest.fixture(scope="session")
def device_ok():
    try:
        sgrt.Context()
    except sgrt.Error as e:
        # .ci/run sets SGRT_REQUIRE_DEVICE=1: in CI no device is a failure,
        # not a pass of skipped tests (tests/support/support.h).
        if os.environ.get("SGRT_REQUIRE_DEVICE") == "1":
            pytest.fail("no OpenCL device, and SGRT_REQUIRE_DEVICE=1 makes that a failure: %s" % e)
        pytest.skip("no OpenCL device: %s" % e)
    return True


def random_rays(scene, n, seed):
    """Rays from points around the scene's box towards points inside it, with
    a few finite tmax and tmin > 0."""
    rng = np.random.default_rng(seed)
    info = scene.info()
    lo = np.array(info["bounds_min"], dtype=np.float64)
    hi = np.array(info["bounds_max"], dtype=np.float64)
    c, ext = 0.5 * (lo + hi), np.maximum(hi - lo, 1e-3)
    o = c + (rng.random((n, 3)) - 0.5) * ext * 2.0
    target = c + (rng.random((n, 3)) - 0.5) * ext
    d = target - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    tmin = np.zeros(n)
    tmax = np.full(n, np.inf)
    tmax[::7] = np.linalg.norm(ext) * 0.5
    tmin[::11] = np.linalg.norm(ext) * 0.05
    return o.astype(np.float32), d.astype(np.float32), tmin.astype(np.float32), tmax.astype(np.float32)


def brute_force(vertices, triangles, o, d, tmin, tmax, eps):
    """Closest hit of every ray in float64 (Moeller-Trumbore), counting a
    triangle as hit when its barycentrics are >= -eps (eps > 0: a loose
    test, eps < 0: a strict one) and t in [tmin - eps', tmax + eps').
    Returns t (inf: miss), prim (-1), u, v of the closest hit, and the full
    (rays x triangles) t matrix with u and v."""
    V = vertices.astype(np.float64)
    T = triangles.astype(np.int64)
    a, b, c = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]
    e1, e2 = b - a, c - a
    O = o.astype(np.float64)[:, None, :]
    D = d.astype(np.float64)[:, None, :]
    p = np.cross(D, e2[None])
    det = np.einsum("rtk,tk->rt", p, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = O - a[None]
        u = np.einsum("rtk,rtk->rt", s, p) * inv
        q = np.cross(s, e1[None])
        v = np.einsum("rtk,rtk->rt", D, np.broadcast_to(q, s.shape)) * inv
        t = np.einsum("rtk,tk->rt", q, e2) * inv
    scale = np.maximum(1.0, np.abs(t))
    teps = abs(eps) * scale * (1 if eps > 0 else -1)
    ok = (det != 0) & np.isfinite(t) & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps)
    ok &= (t >= tmin.astype(np.float64)[:, None] - teps) & (t < tmax.astype(np.float64)[:, None] + teps)
    tt = np.where(ok, t, np.inf)
    prim = np.argmin(tt, axis=1) if tt.shape[1] else np.zeros(len(o), dtype=np.int64)
    best = tt[np.arange(len(o)), prim] if tt.shape[1] else np.full(len(o), np.inf)
    prim = np.where(np.isfinite(best), prim, -1)
    return best, prim, tt, u, v
