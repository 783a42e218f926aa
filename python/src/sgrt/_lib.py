"""ctypes declarations of the public C API (include/sgrt/sgrt.h, layout.h).

Only the functions and structures of sgrt.h are used: the C API is the one
boundary between this package and the library. Structure layouts mirror the
header field for field; _check_layouts() compares the sizes the library
reports where it can.
"""
import ctypes as C
import os

u32 = C.c_uint32
u64 = C.c_uint64
f32 = C.c_float
f64 = C.c_double


class SceneInfo(C.Structure):
    _fields_ = [
        ("num_triangles", u32), ("num_vertices", u32), ("num_materials", u32), ("num_lights", u32),
        ("num_emissive", u32), ("num_degenerate", u32), ("width", u32), ("height", u32),
        ("bounds_min", f32 * 3), ("bounds_max", f32 * 3), ("load_seconds", f64),
        ("eye", f32 * 3), ("look_at", f32 * 3), ("up", f32 * 3), ("fov_deg", f32),
    ]


class LoadOptions(C.Structure):
    _fields_ = [("subdivide", u32), ("quiet", C.c_int)]


class ContextOptions(C.Structure):
    _fields_ = [("device", C.c_char_p), ("cache_dir", C.c_char_p), ("no_cache", C.c_int),
                ("verbose", C.c_int), ("generic", C.c_int)]


class AccelParams(C.Structure):
    _fields_ = [("resolution", u32), ("max_depth", u32), ("leaf_size", u32), ("cost_traversal", f32),
                ("cost_intersect", f32), ("big_threshold", f32), ("threads", u32), ("split_budget", f32)]


class AccelInfo(C.Structure):
    _fields_ = [
        ("type", u32), ("params", AccelParams),
        ("num_nodes", u64), ("num_inner", u64), ("num_leaves", u64),
        ("max_depth", u32), ("mean_leaf_depth", f64), ("num_references", u64),
        ("bytes_nodes", u64), ("bytes_indices", u64), ("bytes_planes", u64),
        ("bytes_triangles", u64), ("bytes_order", u64),
        ("surface_area", f64), ("sah_cost", f64), ("stack_size", u32), ("build_seconds", f64),
    ]


class TracerOptions(C.Structure):
    _fields_ = [("occluded", C.c_int), ("counters", C.c_int)]


class Image(C.Structure):
    _fields_ = [("width", u32), ("height", u32), ("rgba", C.POINTER(f32))]


class ErrorRow(C.Structure):
    _fields_ = [("pass_", u32), ("spp", u32), ("elapsed_s", f64), ("kernel_s", f64),
                ("rmse", f64), ("rel_mse", f64)]


class RenderOptions(C.Structure):
    _fields_ = [
        ("mode", C.c_int), ("spp", u32), ("bounces", u32), ("seed", u32), ("progress", C.c_int),
        ("kernel_seconds", C.POINTER(f64)),
        ("cancel", C.POINTER(C.c_int)), ("reference", C.POINTER(Image)), ("error_log", C.c_char_p),
        ("pass_spp", u32), ("samples_done", C.POINTER(u32)), ("nonfinite_samples", C.POINTER(u64)),
        ("error_rows", C.POINTER(ErrorRow)), ("error_rows_cap", u32), ("error_rows_done", C.POINTER(u32)),
    ]


P = C.c_void_p
STATUS = C.c_int

# name: (restype, argtypes)
_FUNCS = {
    "sgrt_status_string": (C.c_char_p, [STATUS]),
    "sgrt_status_name": (C.c_char_p, [STATUS]),
    "sgrt_last_error": (C.c_char_p, []),
    "sgrt_last_status": (STATUS, []),
    "sgrt_clear_error": (None, []),
    "sgrt_scene_load": (STATUS, [C.c_char_p, C.POINTER(LoadOptions), C.POINTER(P)]),
    "sgrt_scene_builtin": (STATUS, [C.c_char_p, C.POINTER(P)]),
    "sgrt_scene_builtin_names": (C.c_char_p, []),
    "sgrt_scene_create": (STATUS, [P, u32, P, u32, C.POINTER(P)]),
    "sgrt_scene_destroy": (None, [P]),
    "sgrt_scene_get_info": (None, [P, C.POINTER(SceneInfo)]),
    "sgrt_scene_get_mesh": (None, [P, P, P]),
    "sgrt_scene_set_size": (STATUS, [P, u32, u32]),
    "sgrt_scene_set_camera": (STATUS, [P, C.POINTER(f32), C.POINTER(f32), C.POINTER(f32), f32]),
    "sgrt_context_create": (STATUS, [C.POINTER(ContextOptions), C.POINTER(P)]),
    "sgrt_context_destroy": (None, [P]),
    "sgrt_context_device_description": (C.c_char_p, [P]),
    "sgrt_device_count": (STATUS, [C.POINTER(u32)]),
    "sgrt_device_describe": (STATUS, [u32, C.c_char_p, C.c_size_t]),
    "sgrt_accel_type_parse": (STATUS, [C.c_char_p, C.POINTER(u32)]),
    "sgrt_accel_type_name": (C.c_char_p, [u32]),
    "sgrt_accel_type_available": (C.c_int, [u32]),
    "sgrt_accel_type_default": (u32, []),
    "sgrt_accel_build": (STATUS, [P, u32, C.POINTER(AccelParams), C.POINTER(P)]),
    "sgrt_accel_destroy": (None, [P]),
    "sgrt_accel_get_info": (None, [P, C.POINTER(AccelInfo)]),
    "sgrt_tracer_create": (STATUS, [P, P, C.POINTER(TracerOptions), C.POINTER(P)]),
    "sgrt_tracer_trace": (STATUS, [P, P, u32, P, P, C.POINTER(f64)]),
    "sgrt_tracer_destroy": (None, [P]),
    "sgrt_rays_pack": (None, [u32, P, C.c_size_t, P, C.c_size_t, P, C.c_size_t, P, C.c_size_t, P]),
    "sgrt_image_create": (STATUS, [u32, u32, C.POINTER(C.POINTER(Image))]),
    "sgrt_image_destroy": (None, [C.POINTER(Image)]),
    "sgrt_image_read_exr": (STATUS, [C.c_char_p, C.POINTER(C.POINTER(Image))]),
    "sgrt_image_write_exr": (STATUS, [C.POINTER(Image), C.c_char_p, C.c_int]),
    "sgrt_image_write_png": (STATUS, [C.POINTER(Image), C.c_char_p]),
    "sgrt_render": (STATUS, [P, P, P, C.POINTER(RenderOptions), C.POINTER(C.POINTER(Image))]),
}


def library_path():
    """libsgrt.so inside the installed package, or $SGRT_LIBRARY when set
    (a development build: build/libsgrt.so with -DSGRT_BUILD_SHARED=ON)."""
    env = os.environ.get("SGRT_LIBRARY")
    if env:
        return env
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "libsgrt.so")


def load():
    path = library_path()
    if not os.path.exists(path):
        raise ImportError("sgrt: %s not found (install the package with `pip install ./python` "
                          "from the repository, or set SGRT_LIBRARY)" % path)
    lib = C.CDLL(path)
    for name, (res, args) in _FUNCS.items():
        fn = getattr(lib, name)
        fn.restype = res
        fn.argtypes = args
    return lib


lib = load()
