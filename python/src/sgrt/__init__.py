"""sgrt: Splitted Grid ray tracing on OpenCL, from numpy.

    import numpy as np, sgrt
    scene = sgrt.Scene.builtin("cornell")          # or Scene.load(path), Scene.from_arrays(v, f)
    accel = sgrt.Accel(scene, "sg-sah")            # parameters as on the command line: res=, depth=, ...
    t, prim, u, v = accel.trace(origins, directions)
    image = sgrt.render(scene, accel=accel, mode="pathtrace", spp=16)   # (height, width, 4) float32

Every library error is raised as sgrt.Error carrying the library's message
(sgrt_last_error()) and status name; invalid Python arguments raise
ValueError or TypeError before anything reaches the library.
"""
import ctypes as C
import math
import os

import numpy as np

from . import _lib
from ._lib import lib

__all__ = ["Error", "Scene", "Accel", "Context", "Hits", "render", "devices", "accels", "default_accel",
           "builtin_scenes", "pack_rays", "read_exr", "write_exr", "write_png", "NO_HIT", "COUNTER_DTYPE",
           "ERROR_ROW_DTYPE"]
__version__ = "0.1.0"

NO_HIT = 0xFFFFFFFF
"""prim of a miss (its t is +inf), as SGRT_NO_HIT of the C API."""

COUNTER_DTYPE = np.dtype([("pit", "<u4"), ("tin", "<u4"), ("tln", "<u4"), ("push", "<u4"), ("pop", "<u4"),
                          ("stack_bytes", "<u4"), ("node_bytes", "<u4"), ("pad0", "<u4")])
"""One sgrt_counters record (DESIGN.md section 6): primitive tests, inner and
leaf nodes traversed, stack pushes and pops, stack and node bytes."""

ERROR_ROW_DTYPE = np.dtype([("pass", "<u4"), ("spp", "<u4"), ("elapsed_s", "<f8"), ("kernel_s", "<f8"),
                            ("rmse", "<f8"), ("rel_mse", "<f8")])
"""One row of the error against time (the columns of sgrt render --error-log)."""

_STATUS_NO_DEVICE = 9  # SGRT_ERR_NO_DEVICE


class Error(RuntimeError):
    """A failure of the library: .status (the sgrt_status code), .status_name
    ("SGRT_ERR_PARSE", ...) and the library's message as str(e)."""

    def __init__(self, status, message):
        self.status = int(status)
        self.status_name = lib.sgrt_status_name(status).decode()
        if not message:
            message = lib.sgrt_status_string(status).decode()
        super().__init__(message)


def _check(status, what=None):
    if status != 0:
        msg = lib.sgrt_last_error().decode(errors="replace")
        lib.sgrt_clear_error()
        raise Error(status, "%s: %s" % (what, msg) if what and msg else msg)


def _bytes(s):
    return None if s is None else os.fsencode(s)


# ---- devices and contexts ---------------------------------------------------

def devices():
    """Every OpenCL device as the line of `sgrt info --devices`, in index order
    (the indices of device=)."""
    n = _lib.u32()
    _check(lib.sgrt_device_count(C.byref(n)))
    out = []
    buf = C.create_string_buffer(2048)
    for i in range(n.value):
        _check(lib.sgrt_device_describe(i, buf, len(buf)))
        out.append(buf.value.decode(errors="replace"))
    return out


class Context:
    """An OpenCL device, its queue and the kernel binary cache.

    device: index (int or "1") or case-insensitive name substring, as
    --device; None: the first GPU, else the first CPU. cache_dir: kernel
    binary cache (None: $SGRT_CACHE_DIR, else ~/.cache/sgrt/kernels);
    no_cache: never read or write it; generic: no kernel specialisation."""

    def __init__(self, device=None, cache_dir=None, no_cache=False, generic=False, verbose=False):
        self._ptr = None
        opt = _lib.ContextOptions(_bytes(None if device is None else str(device)), _bytes(cache_dir),
                                  int(bool(no_cache)), int(bool(verbose)), int(bool(generic)))
        ptr = C.c_void_p()
        _check(lib.sgrt_context_create(C.byref(opt), C.byref(ptr)))
        self._ptr = ptr

    @property
    def device(self):
        """"device name (platform, driver version)"."""
        return lib.sgrt_context_device_description(self._ptr).decode(errors="replace")

    def close(self):
        if self._ptr:
            lib.sgrt_context_destroy(self._ptr)
            self._ptr = None

    def __del__(self):
        self.close()

    def __repr__(self):
        return "sgrt.Context(%r)" % self.device


_contexts = {}


def _context(device=None, context=None):
    """The given context, else one shared context per device string."""
    if context is not None:
        if not isinstance(context, Context):
            raise TypeError("context must be an sgrt.Context")
        return context
    key = None if device is None else str(device)
    if key not in _contexts:
        _contexts[key] = Context(key)
    return _contexts[key]


# ---- scenes -------------------------------------------------------------------

def builtin_scenes():
    """Names of the built-in scenes ("random:N" and "sphere:N" take a count)."""
    return [n.strip() for n in lib.sgrt_scene_builtin_names().decode().split(",") if n.strip()]


def _vec3(name, v):
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError("%s: %r is not three finite numbers" % (name, v))
    return (_lib.f32 * 3)(*a.tolist())


class Scene:
    """A loaded scene: triangles, materials, camera, lights, image size."""

    def __init__(self, ptr, name):
        self._ptr = ptr
        self.name = name

    @classmethod
    def load(cls, path, subdivide=0, quiet=False):
        """A scene file (.json) or bare mesh (.obj, .obj.gz, .ply); relative mesh
        paths are searched as by the sgrt command. subdivide=N splits every
        triangle into N*N."""
        path = os.fspath(path)
        opt = _lib.LoadOptions(_u32("subdivide", subdivide, 0), int(bool(quiet)))
        ptr = C.c_void_p()
        _check(lib.sgrt_scene_load(_bytes(path), C.byref(opt), C.byref(ptr)))
        return cls(ptr, path)

    @classmethod
    def builtin(cls, name):
        """A built-in scene by name (builtin_scenes()): "cornell", "random:1000", ..."""
        ptr = C.c_void_p()
        _check(lib.sgrt_scene_builtin(str(name).encode(), C.byref(ptr)))
        return cls(ptr, "builtin:" + str(name))

    @classmethod
    def from_arrays(cls, vertices, triangles):
        """vertices: (V, 3) floats; triangles: (T, 3) vertex indices. The scene gets
        the default material, a framing camera and one point light, as a bare mesh."""
        v = np.ascontiguousarray(vertices, dtype=np.float32)
        t = np.asarray(triangles)
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError("vertices: expected shape (V, 3), got %s" % (v.shape,))
        if t.ndim != 2 or t.shape[1] != 3:
            raise ValueError("triangles: expected shape (T, 3), got %s" % (t.shape,))
        if t.size and not np.issubdtype(t.dtype, np.integer):
            raise ValueError("triangles: expected integer vertex indices, got %s" % t.dtype)
        if t.size and (t.min() < 0 or t.max() > 0xFFFFFFFE):
            raise ValueError("triangles: vertex index %d out of range (%d vertices)"
                             % (t.min() if t.min() < 0 else t.max(), len(v)))
        if len(v) > 0xFFFFFFFF or len(t) > 0xFFFFFFFF:
            raise ValueError("at most 2^32 - 1 vertices and triangles")
        t = np.ascontiguousarray(t, dtype=np.uint32)
        ptr = C.c_void_p()
        _check(lib.sgrt_scene_create(v.ctypes.data, len(v), t.ctypes.data, len(t), C.byref(ptr)))
        return cls(ptr, "arrays")

    def info(self):
        """The figures of `sgrt info` for the scene, as a dict."""
        i = _lib.SceneInfo()
        lib.sgrt_scene_get_info(self._ptr, C.byref(i))
        return {
            "triangles": i.num_triangles, "vertices": i.num_vertices, "materials": i.num_materials,
            "point_lights": i.num_lights, "emissive": i.num_emissive, "degenerate": i.num_degenerate,
            "width": i.width, "height": i.height,
            "bounds_min": tuple(i.bounds_min), "bounds_max": tuple(i.bounds_max),
            "load_seconds": i.load_seconds,
            "camera": {"eye": tuple(i.eye), "look_at": tuple(i.look_at), "up": tuple(i.up), "fov": i.fov_deg},
        }

    def mesh(self):
        """(vertices, triangles): (V, 3) float32 and (T, 3) uint32 copies; row i
        of triangles is the triangle id i that hits report."""
        info = self.info()
        v = np.empty((info["vertices"], 3), dtype=np.float32)
        t = np.empty((info["triangles"], 3), dtype=np.uint32)
        lib.sgrt_scene_get_mesh(self._ptr, v.ctypes.data, t.ctypes.data)
        return v, t

    def set_camera(self, eye=None, look=None, up=None, fov=None):
        """Override the camera (None keeps a value), as --eye --look --up --fov."""
        if fov is not None and not (math.isfinite(fov) and 0 < fov < 180):
            raise ValueError("fov: %r is not a field of view in (0, 180) degrees" % (fov,))
        _check(lib.sgrt_scene_set_camera(self._ptr, None if eye is None else _vec3("eye", eye),
                                         None if look is None else _vec3("look", look),
                                         None if up is None else _vec3("up", up), float(fov or 0.0)))

    def set_size(self, width=None, height=None):
        """Override the image size (None keeps it), as --width --height."""
        _check(lib.sgrt_scene_set_size(self._ptr, _u32("width", width or 0, 0), _u32("height", height or 0, 0)))

    def camera_rays(self, width=None, height=None):
        """Pinhole camera rays of the scene's camera, row-major from the top
        left, one per pixel centre: (origins, directions), each (H*W, 3) float32.
        (The render kernels use the same camera model.)"""
        info = self.info()
        w = int(width or info["width"])
        h = int(height or info["height"])
        cam = info["camera"]
        eye = np.array(cam["eye"], dtype=np.float64)
        fwd = np.array(cam["look_at"], dtype=np.float64) - eye
        fwd /= np.linalg.norm(fwd)
        right = np.cross(fwd, np.array(cam["up"], dtype=np.float64))
        right /= np.linalg.norm(right)
        up = np.cross(right, fwd)
        th = math.tan(math.radians(cam["fov"]) * 0.5)
        xs = ((np.arange(w) + 0.5) / w * 2.0 - 1.0) * th * (w / h)
        ys = (1.0 - (np.arange(h) + 0.5) / h * 2.0) * th
        d = fwd[None, None, :] + xs[None, :, None] * right[None, None, :] + ys[:, None, None] * up[None, None, :]
        d = d.reshape(-1, 3)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        o = np.broadcast_to(eye.astype(np.float32), d.shape)
        return np.ascontiguousarray(o), d.astype(np.float32)

    def close(self):
        if getattr(self, "_ptr", None):
            lib.sgrt_scene_destroy(self._ptr)
            self._ptr = None

    def __del__(self):
        self.close()

    def __repr__(self):
        return "sgrt.Scene(%r, %d triangles)" % (self.name, self.info()["triangles"])


# ---- structures ------------------------------------------------------------------

def accels():
    """The structures this build implements, by name (the default first)."""
    names = []
    t = 0
    while lib.sgrt_accel_type_name(t) != b"?":  # every id of the registry, Embree last
        if lib.sgrt_accel_type_available(t):
            names.append(lib.sgrt_accel_type_name(t).decode())
        t += 1
    d = default_accel()
    return [d] + [n for n in names if n != d]


def default_accel():
    """The structure used when none is named: the fastest one (bvh)."""
    return lib.sgrt_accel_type_name(lib.sgrt_accel_type_default()).decode()


def _u32(name, v, lo):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not (lo <= v <= 0xFFFFFFFF):
        raise ValueError("%s: %r is not an integer >= %d" % (name, v, lo))
    return int(v)


def _positive(name, v, zero_ok=False):
    try:
        f = float(v)
    except (TypeError, ValueError):
        f = float("nan")
    if isinstance(v, bool) or not (math.isfinite(f) and f <= 1e30 and (f >= 0 if zero_ok else f > 0)):
        raise ValueError("%s: %r is not a %s finite number" % (name, v, "non-negative" if zero_ok else "positive"))
    return f


# keyword: (field, kind) -- the options of the sgrt command without the dashes
_PARAMS = {"res": ("resolution", "u32"), "depth": ("max_depth", "u32"), "leaf": ("leaf_size", "u32"),
           "cost_t": ("cost_traversal", "pos"), "cost_i": ("cost_intersect", "pos"),
           "big": ("big_threshold", "pos"), "threads": ("threads", "u32"), "split": ("split_budget", "split")}


class Hits(tuple):
    """(t, prim, u, v) arrays of one trace: t float32 (+inf on a miss), prim
    uint32 (NO_HIT on a miss), u, v float32 barycentrics of vertices 1 and 2.
    .counters: COUNTER_DTYPE array (trace(counters=True)) or None;
    .kernel_seconds: device time of the traversal kernel."""

    def __new__(cls, t, prim, u, v, counters=None, kernel_seconds=0.0):
        self = super().__new__(cls, (t, prim, u, v))
        self.counters = counters
        self.kernel_seconds = kernel_seconds
        return self

    t = property(lambda self: self[0])
    prim = property(lambda self: self[1])
    u = property(lambda self: self[2])
    v = property(lambda self: self[3])

    @property
    def hit(self):
        """Boolean array: the ray hit something."""
        return self[1] != NO_HIT


def _aligned_empty(shape, dtype, align=4096):
    """An empty array whose data starts on a page: the library then lets the
    device use it in place instead of copying it (sgrt_tracer_create)."""
    nbytes = int(np.prod(shape)) * np.dtype(dtype).itemsize
    buf = np.empty(nbytes + align, dtype=np.uint8)
    off = (-buf.ctypes.data) % align
    return buf[off:off + nbytes].view(dtype).reshape(shape)


def pack_rays(origins, directions, tmin=0.0, tmax=math.inf):
    """The (N, 8) float32 sgrt_ray records (ox oy oz tmin dx dy dz tmax) of
    origins and directions ((N, 3) or (3,) each) and tmin, tmax (scalars or
    (N,)); Accel.trace takes these directly as rays= to skip the packing."""
    o = np.ascontiguousarray(origins, dtype=np.float32)
    d = np.ascontiguousarray(directions, dtype=np.float32)
    if d.ndim != 2 or d.shape[1] != 3:
        raise ValueError("directions: expected shape (N, 3), got %s" % (d.shape,))
    n = d.shape[0]
    if o.shape not in ((n, 3), (3,)):
        raise ValueError("origins: expected shape (%d, 3) or (3,), got %s" % (n, o.shape))
    if n > 0xFFFFFFFF:
        raise ValueError("at most 2^32 - 1 rays in one trace")
    lim = []
    for name, val in (("tmin", tmin), ("tmax", tmax)):
        a = np.asarray(val, dtype=np.float32)
        if a.ndim:
            a = np.ascontiguousarray(a)
        if a.shape not in ((), (n,)):
            raise ValueError("%s: expected a number or shape (%d,), got %s" % (name, n, a.shape))
        lim.append(a)
    rays = _aligned_empty((n, 8), np.float32)
    # packed by the library: numpy's strided column writes cost about 30 ms
    # per million rays, the library's loop about 7
    lib.sgrt_rays_pack(n, o.ctypes.data, 3 if o.ndim == 2 else 0, d.ctypes.data, 3,
                       lim[0].ctypes.data, 1 if lim[0].ndim else 0, lim[1].ctypes.data, 1 if lim[1].ndim else 0,
                       rays.ctypes.data)
    return rays


class Accel:
    """An acceleration structure over a scene, built on the host.

    type: "bvh" (default), "brute", "sg", "sg-sah", "lsg", "lsg-sah", "kd", "sg-sah-b", "ilsg", "ilsg-q",
    "embree" (when the library was built with Embree). Parameters as the
    command's options, with the same defaults (absent or 0: the seed's
    value): res, depth, leaf, cost_t, cost_i, big, split (0: no spatial
    splits), threads. device / context: where trace() runs (as --device)."""

    def __init__(self, scene, type=None, device=None, context=None, **params):
        self._ptr = None
        self._tracers = {}
        if not isinstance(scene, Scene):
            raise TypeError("scene must be an sgrt.Scene")
        name = default_accel() if type is None else str(type)
        t = _lib.u32()
        _check(lib.sgrt_accel_type_parse(name.encode(), C.byref(t)))
        p = _lib.AccelParams()
        for k, v in params.items():
            if k not in _PARAMS:
                raise TypeError("unknown structure parameter %r (expected one of %s)" % (k, ", ".join(_PARAMS)))
            field, kind = _PARAMS[k]
            if kind == "u32":
                setattr(p, field, _u32(k, v, 1))
            elif kind == "pos":
                setattr(p, field, _positive(k, v))
            else:  # split: 0 turns spatial splits off (-1 in the C API), as --split 0
                f = _positive(k, v, zero_ok=True)
                setattr(p, field, f if f > 0 else -1.0)
        ptr = C.c_void_p()
        _check(lib.sgrt_accel_build(scene._ptr, t.value, C.byref(p), C.byref(ptr)))
        self._ptr = ptr
        self.scene = scene  # the scene must outlive the accel
        self.type = lib.sgrt_accel_type_name(t.value).decode()
        self._device, self._context = device, context
        self.context = None

    def info(self):
        """The figures of `sgrt info --accel` as a dict (DESIGN.md section 6)."""
        i = _lib.AccelInfo()
        lib.sgrt_accel_get_info(self._ptr, C.byref(i))
        p = i.params
        tris = self.scene.info()["triangles"]
        mem = i.bytes_nodes + i.bytes_indices + i.bytes_planes
        return {
            "accel": lib.sgrt_accel_type_name(i.type).decode(),
            "params": {"res": p.resolution, "depth": p.max_depth, "leaf": p.leaf_size, "cost_t": p.cost_traversal,
                       "cost_i": p.cost_intersect, "big": p.big_threshold, "split": p.split_budget,
                       "threads": p.threads},
            "build_seconds": i.build_seconds, "nodes": i.num_nodes, "inner": i.num_inner, "leaves": i.num_leaves,
            "max_depth": i.max_depth, "mean_leaf_depth": i.mean_leaf_depth, "references": i.num_references,
            "memory_bytes": mem, "bytes_nodes": i.bytes_nodes, "bytes_indices": i.bytes_indices,
            "bytes_planes": i.bytes_planes, "bytes_triangles": i.bytes_triangles, "bytes_order": i.bytes_order,
            "bytes_per_triangle": mem / tris if tris else 0.0,
            "duplication": i.num_references / tris if tris and i.num_references else 0.0,
            "surface_area": i.surface_area, "sah_cost": i.sah_cost, "stack_entries": i.stack_size,
        }

    def _tracer(self, occluded, counters):
        key = (bool(occluded), bool(counters))
        tr = self._tracers.get(key)
        if tr is None:
            if self.context is None:
                self.context = _context(self._device, self._context)
            opt = _lib.TracerOptions(int(key[0]), int(key[1]))
            tr = C.c_void_p()
            _check(lib.sgrt_tracer_create(self.context._ptr, self._ptr, C.byref(opt), C.byref(tr)))
            self._tracers[key] = tr
        return tr

    def trace(self, origins=None, directions=None, tmin=0.0, tmax=math.inf, occluded=False, counters=False,
              rays=None):
        """Trace rays on the device: closest hit, or any hit with occluded=True
        (then a hit is some hit before tmax). A ray hits in [tmin, tmax).
        Returns Hits: t, prim, u, v = accel.trace(o, d). counters=True uses the
        statistics build and fills Hits.counters. rays=: (N, 8) float32
        records of pack_rays() instead of origins and directions."""
        if rays is None:
            if origins is None or directions is None:
                raise TypeError("trace needs origins and directions (or rays=)")
            rays = pack_rays(origins, directions, tmin, tmax)
        elif not isinstance(rays, np.ndarray) or rays.dtype != np.float32 or rays.ndim != 2 or \
                rays.shape[1] != 8 or not rays.flags.c_contiguous:
            raise ValueError("rays: expected a C-contiguous (N, 8) float32 array (pack_rays)")
        n = rays.shape[0]
        tr = self._tracer(occluded, counters)
        hits = _aligned_empty((n, 4), np.float32)
        cnt = np.zeros(n, dtype=COUNTER_DTYPE) if counters else None
        ks = _lib.f64()
        _check(lib.sgrt_tracer_trace(tr, rays.ctypes.data, n, hits.ctypes.data,
                                     None if cnt is None else cnt.ctypes.data, C.byref(ks)))
        return Hits(hits[:, 0], hits[:, 1].view(np.uint32), hits[:, 2], hits[:, 3], cnt, ks.value)

    def close(self):
        for tr in getattr(self, "_tracers", {}).values():
            lib.sgrt_tracer_destroy(tr)
        self._tracers = {}
        if getattr(self, "_ptr", None):
            lib.sgrt_accel_destroy(self._ptr)
            self._ptr = None

    def __del__(self):
        self.close()

    def __repr__(self):
        return "sgrt.Accel(%r, %r)" % (self.scene.name, self.type)


# ---- images and rendering -------------------------------------------------------------

def _image_to_numpy(img_ptr):
    img = img_ptr.contents
    a = np.ctypeslib.as_array(img.rgba, shape=(img.height, img.width, 4)).copy()
    lib.sgrt_image_destroy(img_ptr)
    return a


def _numpy_to_image(a, name="image"):
    a = np.asarray(a, dtype=np.float32)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise ValueError("%s: expected shape (H, W, 4) or (H, W, 3), got %s" % (name, a.shape))
    h, w = a.shape[:2]
    ptr = C.POINTER(_lib.Image)()
    _check(lib.sgrt_image_create(w, h, C.byref(ptr)))
    dst = np.ctypeslib.as_array(ptr.contents.rgba, shape=(h, w, 4))
    dst[..., :a.shape[2]] = a
    if a.shape[2] == 3:
        dst[..., 3] = 1.0
    return ptr


def read_exr(path):
    """An OpenEXR image as a (H, W, 4) float32 array."""
    ptr = C.POINTER(_lib.Image)()
    _check(lib.sgrt_image_read_exr(_bytes(os.fspath(path)), C.byref(ptr)))
    return _image_to_numpy(ptr)


def write_exr(image, path, half=False):
    """Write a (H, W, 4 or 3) array as OpenEXR (float, or half)."""
    ptr = _numpy_to_image(image)
    try:
        _check(lib.sgrt_image_write_exr(ptr, _bytes(os.fspath(path)), int(bool(half))))
    finally:
        lib.sgrt_image_destroy(ptr)


def write_png(image, path):
    """Write a tone-mapped (clamp, sRGB) 8-bit PNG of a (H, W, 4 or 3) array."""
    ptr = _numpy_to_image(image)
    try:
        _check(lib.sgrt_image_write_png(ptr, _bytes(os.fspath(path))))
    finally:
        lib.sgrt_image_destroy(ptr)


def render(scene, accel=None, mode="raycast", spp=4, bounces=4, seed=0, pass_spp=0, reference=None,
           device=None, context=None):
    """Render the scene into a (height, width, 4) float32 RGBA array, rows top
    to bottom, as sgrt render. accel: an Accel over this scene, or a
    structure name (default bvh). mode: "raycast" or "pathtrace" (spp,
    bounces, seed, pass_spp as the command's options). reference: with
    pathtrace, a (H, W, 4 or 3) array or an EXR path; then the result is
    (image, rows) with rows an ERROR_ROW_DTYPE array, one row per pass
    (elapsed and kernel seconds, RMSE and relative MSE against it)."""
    if not isinstance(scene, Scene):
        raise TypeError("scene must be an sgrt.Scene")
    if mode not in ("raycast", "pathtrace"):
        raise ValueError("mode: %r: expected raycast or pathtrace" % (mode,))
    if reference is not None and mode != "pathtrace":
        raise ValueError("reference needs mode='pathtrace'")
    if accel is None or isinstance(accel, str):
        accel = Accel(scene, accel, device=device, context=context)
    elif not isinstance(accel, Accel):
        raise TypeError("accel must be an sgrt.Accel or a structure name")
    elif accel.scene is not scene:
        raise ValueError("accel was built over another scene")
    ctx = _context(device, context) if (device is not None or context is not None) else \
        (accel.context or _context(accel._device, accel._context))
    opt = _lib.RenderOptions()
    opt.mode = 1 if mode == "pathtrace" else 0
    opt.spp = _u32("spp", spp, 1)
    opt.bounces = _u32("bounces", bounces, 0)
    opt.seed = _u32("seed", seed, 0)
    opt.pass_spp = _u32("pass_spp", pass_spp, 0)
    ks = _lib.f64()
    opt.kernel_seconds = C.pointer(ks)
    ref_ptr = None
    rows = None
    done = _lib.u32()
    if reference is not None:
        if isinstance(reference, (str, bytes, os.PathLike)):
            ref_ptr = C.POINTER(_lib.Image)()
            _check(lib.sgrt_image_read_exr(_bytes(os.fspath(reference)), C.byref(ref_ptr)))
        else:
            ref_ptr = _numpy_to_image(reference, "reference")
        opt.reference = ref_ptr
        passes = -(-opt.spp // (opt.pass_spp or 1))
        rows = np.zeros(passes, dtype=ERROR_ROW_DTYPE)
        opt.error_rows = rows.ctypes.data_as(C.POINTER(_lib.ErrorRow))
        opt.error_rows_cap = passes
        opt.error_rows_done = C.pointer(done)
    out = C.POINTER(_lib.Image)()
    try:
        _check(lib.sgrt_render(ctx._ptr, scene._ptr, accel._ptr, C.byref(opt), C.byref(out)))
    finally:
        if ref_ptr is not None:
            lib.sgrt_image_destroy(ref_ptr)
    image = _image_to_numpy(out)
    if rows is not None:
        return image, rows[:done.value]
    return image
