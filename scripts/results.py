#!/usr/bin/env python3
"""results.py — turn `sgrt bench` records (out/bench/*.json) into the study's
tables (seed appendices I-VIII) in docs/results.md, the merged records in
docs/results.json, and PNG plots in docs/plots/.

Figures are copied from the records as measured; nothing is rounded up or
filled in: a figure that was not measured is written as "n/m"."""
import argparse
import glob
import json
import os
import platform
import statistics
import subprocess

# The seed's figures (../shared/seed/splitted-grid-slides.txt, appendices I-V,
# VI, VII, VIII), per seed scene. mem in kB as printed there.
SEED = {
    "Head": {"tris": 17684,
             "trav1": [0.068, 0.068, 0.095, 0.088, 0.076, 0.070],
             "trav2": [0.864, 0.846, 1.212, 1.214, 0.868, 0.856],
             "constr": [0.154, 0.123, 0.018, 0.042, 0.029, 0.170],
             "mem": [5086, 779, 221, 201, 421, 1592]},
    "Sponza": {"tris": 279163,
               "trav1": [0.186, 0.187, 0.675, 0.848, 0.214, 0.166],
               "trav2": [9.734, 13.681, 49.812, 62.715, 10.788, 11.277],
               "constr": [2.339, 1.653, 0.364, 0.812, 0.510, 1.276],
               "mem": [64955, 6916, 4183, 3198, 6341, 12568]},
    "Sibenik": {"tris": 76521,
                "trav1": [0.177, 0.173, 0.631, 1.015, 0.179, 0.149],
                "trav2": [9.488, 11.594, 37.129, 69.796, 13.372, 14.252],
                "constr": [0.719, 0.437, 0.096, 0.215, 0.135, 0.375],
                "mem": [21229, 2041, 1133, 897, 1827, 3018]},
    "Dragon": {"tris": 7900000,
               "trav1": [0.339, 0.213, 0.252, 0.244, 0.189, 0.288],
               "trav2": [9.163, 5.300, 6.335, 6.546, 4.027, 7.920],
               "constr": [16.419, 36.507, 10.257, 22.394, 15.256, 16.774],
               "mem": [88925, 118660, 89093, 79855, 172102, 53233]},
}
SEED_COLS = ["sg", "sg-sah", "lsg", "lsg-sah", "bvh", "kd"]
SEED_VI = {  # sa, pit, tin, tln for SG, SG-SAH, LSG, LSG-SAH
    "Head": [(2682, 1256137, 2450626, 85934), (2582, 1554753, 2396075, 52751),
             (2309, 3674168, 4850796, 701910), (2115, 4083506, 4903404, 374400)],
    "Sponza": [(2502832128, 7148465, 30844931, 4511333), (1884039552, 16816158, 18765122, 6165578),
               (3608101120, 55767103, 121796021, 13622717), (2301579008, 137306763, 80391290, 28324701)],
    "Sibenik": [(77896, 7408410, 21771987, 4009849), (58381, 11329798, 25467874, 3931449),
                (108004, 56683329, 106762892, 17754913), (93804, 151301282, 116277187, 49498327)],
    "Dragon": [(3910959, 59099747, 18462513, 2550212), (4867261, 19836105, 20300633, 3198146),
               (4805505, 10710582, 30761915, 5524866), (4596750, 10512202, 30392431, 4071065)],
}
SEED_VII = {  # push, pop, stack MB, node MB for SG, SG-SAH, LSG, LSG-SAH, BVH
    "Head": [(3716016, 2014812, 65.58, 56.75), (3397572, 1799482, 59.48, 55.24), (7886493, 5228711, 150.09, 190.40),
             (7561195, 4835030, 141.86, 189.91), (4249241, 4249241, 32.42, 143.01)],
    "Sponza": [(40116784, 20391289, 692.46, 740.40), (30600991, 18697816, 564.18, 476.54),
               (141342441, 70213106, 2421.06, 4750.08), (112668664, 73521058, 2130.77, 3282.79),
               (37851327, 37851327, 288.78, 1225.62)],
    "Sibenik": [(30364763, 16295460, 533.98, 528.91), (34311111, 22591815, 651.20, 612.91),
                (131615155, 64894307, 2248.87, 4208.14), (168300563, 115881741, 3252.21, 4813.26),
                (27459098, 27459098, 209.50, 901.68)],
    "Dragon": [(24004047, 14492154, 440.55, 442.03), (27985104, 18751708, 534.87, 489.04),
               (47836258, 31671835, 909.90, 1215.63), (45899883, 29835165, 866.72, 1190.44),
               (22821350, 22821350, 174.11, 739.84)],
}
SEED_VIII = {"Head": (273, 2276, 4109), "Sponza": (2300, 37709, 65835), "Sibenik": (627, 11237, 20104),
             "Dragon": (37336, 705242, None)}  # kB at depth 4, 11, 18 (Dragon 18: > 1,500,000 kB)
SCENES = [("head", "Head"), ("crytek-sponza", "Sponza"), ("dabrovic-sponza", None), ("sibenik", "Sibenik"),
          ("stanford-dragon", "Dragon")]
ACCELS = ["sg", "sg-sah", "lsg", "lsg-sah", "bvh", "kd", "sg-sah-b", "ilsg", "ilsg-q", "embree"]
# Structures beyond the seed's (docs/design.md §3): their own table of
# counters per primary ray against SG-SAH and the BVH, and a paired table.
BOUNDED = ["sg-sah-b"]


def load(path):
    with open(path) as f:
        return json.load(f)


def fmt(x, unit=""):
    if x is None:
        return "n/m"
    if isinstance(x, float):
        if x >= 100:
            return f"{x:.0f}{unit}"
        if x >= 1:
            return f"{x:.3f}{unit}"
        return f"{x:.4f}{unit}"
    return f"{x:,}{unit}"


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def machine():
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def pick(records, accel, mode, kernel=None):
    for r in records:
        if r["accel"] == accel and r["mode"] == mode and (kernel is None or r["kernel"] == kernel) \
                and r.get("verdict") == "ok" and "kernel_s_median" in r:
            return r
    return None


def merge_rounds(records):
    """One record per figure. scripts/bench-seed.sh --rounds R times every
    scene R times, each round running the structures one after another; the
    records of one figure (same accel, mode, kernel and size) from the R
    rounds become one: kernel_s_median = the median of the rounds' medians
    (their list in round_medians), min and max over every timed run,
    Mrays/s from that median; build time, memory and counters from the round
    that measured them (round 1: --builds 3 --stats). A round whose oracle
    check failed makes the figure's verdict that failure."""
    groups, order = {}, []
    for r in records:
        k = (r["accel"], r["mode"], r["kernel"], r.get("width"), r.get("height"))
        if k not in groups:
            groups[k] = []
            order.append(k)
        groups[k].append(r)
    out = []
    for k in order:
        g = groups[k]
        if len(g) == 1:
            out.append(g[0])
            continue
        base = dict(max(g, key=lambda r: ("pit" in r, r.get("builds", 0))))
        bad = [r["verdict"] for r in g if r.get("verdict") != "ok"]
        if bad:
            base["verdict"] = bad[0]
        timed = [r for r in g if "kernel_s_median" in r]
        if timed and not bad:
            med = statistics.median(r["kernel_s_median"] for r in timed)
            if "kernel_s_median" in base and base["kernel_s_median"] > 0 and "mrays_per_s" in base:
                base["mrays_per_s"] = base["mrays_per_s"] * base["kernel_s_median"] / med
            elif med > 0 and base.get("rays"):
                # the counters' record carries no time (docs/bounded): Mrays/s
                # from the rays and the timed records' median (design.md §6)
                base["mrays_per_s"] = base["rays"] / med / 1e6
            base["kernel_s_median"] = med
            base["kernel_s_min"] = min(r["kernel_s_min"] for r in timed)
            base["kernel_s_max"] = max(r["kernel_s_max"] for r in timed)
            base["runs"] = sum(r["runs"] for r in timed)
            base["rounds"] = len(timed)
            base["round_medians"] = [r["kernel_s_median"] for r in timed]
        out.append(base)
    return out


def any_record(records, accel):
    for r in records:
        if r["accel"] == accel:
            return r
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--in", dest="inp", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--source", default=None,
                    help="what wrote the records, for the header (default: scripts/bench-seed.sh)")
    a = ap.parse_args()
    os.makedirs(os.path.join(a.out, "plots"), exist_ok=True)
    allrec, md = [], []
    device = None
    md.append("# Results: the study's tables, measured by sgrt\n")
    md.append("Written by %s (do not edit by hand). Seed figures come from "
              "`../shared/seed/splitted-grid-slides.txt` (Intel Core i7-3720QM, C++, JUNO framework, CPU); ours "
              "from the machine below. Absolute times are not comparable across machines: compare the **ratios** "
              "table. `n/m` = not measured (structure not built in this copy, or a run that failed its oracle "
              "check — `sgrt bench` refuses to time a structure whose hits differ from the oracle).\n"
              % (a.source or "`scripts/bench-seed.sh%s`" % (" --quick" if a.quick else "")))
    tables = {}
    rounds = 1
    dates = []
    for scene, seed_name in SCENES:
        # Every record file of the scene: <scene>.<accels>[.pt|.stats].json
        files = sorted(glob.glob(os.path.join(a.inp, scene + ".*json")))
        rec, stats = [], []
        for p in files:
            rec.extend(load(p))
        dates += [r["date"] for r in rec if r.get("date")]
        rec = merge_rounds(rec)
        # Counters: the statistics figures of single-ray kernels.
        stats = [r for r in rec if "pit" in r and r["kernel"] == "single" and r["accel"] != "embree"]
        if not rec:
            continue
        allrec += rec
        if rec:
            device = rec[0]["device"]
        tables[scene] = (rec, stats, seed_name)
        rounds = max([rounds] + [r.get("rounds", 1) for r in rec])
    md.append(f"**Machine**: {machine()}; OpenCL device: {device or 'n/m'}.\n")
    dates.sort()
    if dates:
        md.append(f"**Measured**: {dates[0]} to {dates[-1]} (record dates, UTC).\n")
    md.append("**Protocol** (docs/design.md §6): the scene files of `scenes/`; trav1 = device time of the raycast "
              "kernel (1 primary ray per pixel + 1 any-hit shadow ray per light, Lambert); trav2 = path tracing "
              "(4 spp, 4 bounces) where measured; constr = median host build time; mem = bytes of nodes + "
              "indices + planes (ILSG: its header, docs/ilsg.md; triangles excluded; LSG, LSG-SAH, BVH and ILSG have no index buffer, their "
              "triangles are uploaded in leaf order, docs/experiments.md \"Triangle order\"; the BVH's spatial splits "
              "upload a cut triangle once per reference, and its mem counts those copies, 48 bytes each, as "
              "indices: docs/experiments.md \"BVH spatial splits\"); " +
              ("times are medians of the runs after a warm-up. " if rounds == 1 else
               f"every scene was timed in {rounds} rounds (each round runs the structures one after another, "
               "every figure as a warm-up and then its timed runs); a time is the median of the rounds' medians "
               "(results.json keeps each round's median in round_medians), so a burst of load on a shared "
               "machine moves one round of one structure, not the figure. ") +
              "Mrays/s for primary rays with the single-ray and the packet kernel.\n")

    ratio_rows = []
    for scene, (rec, stats, seed_name) in tables.items():
        tris = rec[0]["triangles"] if rec else 0
        w, h = (rec[0]["width"], rec[0]["height"]) if rec else (0, 0)
        md.append(f"\n## {scene} ({tris:,} triangles, {w}x{h})" + (f" — seed: {seed_name}" if seed_name else "") + "\n")
        cols = [x for x in ACCELS if any_record(rec, x)]
        md.append("| figure | " + " | ".join(c.upper() for c in cols) + " |")
        md.append("|---" * (len(cols) + 1) + "|")
        row = {}
        for c in cols:
            r = any_record(rec, c)
            rc = pick(rec, c, "raycast")
            pt = pick(rec, c, "pathtrace")
            ps = pick(rec, c, "primary", "single")
            pp = pick(rec, c, "primary", "packet") or pick(rec, c, "primary", "packet16")
            ds = pick(rec, c, "diffuse", "single")
            prm = r["params"]
            row[c] = {
                "trav1": rc["kernel_s_median"] if rc else None,
                "trav2": pt["kernel_s_median"] if pt else None,
                "constr": r["build_s_median"],
                "mem": r["mem_bytes"],
                "bpt": r["mem_bytes"] / tris if tris else None,
                "param": (f"r={prm['res']} d={prm['depth']}" if c.startswith(("sg", "lsg")) else
                          (f"classes={prm['res']} leaf={prm['leaf']}" if c in ("ilsg", "ilsg-q") else
                           ("robust" if c == "embree" else f"d={prm['depth']}"))),
                "prim1": ps["mrays_per_s"] if ps else None,
                "primP": pp["mrays_per_s"] if pp else None,
                "diff1": ds["mrays_per_s"] if ds else None,
            }
        ptr = next((r for r in rec if r["mode"] == "pathtrace"), None)
        trav2_label = f"trav2 (s, {ptr['width']}x{ptr['height']}, 4 spp, 4 bounces)" if ptr else "trav2 (s)"
        for key, label, unit in [("trav1", "trav1 (s)", ""), ("trav2", trav2_label, ""), ("constr", "constr (s)", ""),
                                 ("mem", "mem (KiB)", ""), ("bpt", "mem / triangle (B)", ""), ("param", "param", ""),
                                 ("prim1", "primary Mrays/s, single", ""), ("primP", "primary Mrays/s, packet (Embree: 16-ray packets)", ""),
                                 ("diff1", "diffuse Mrays/s, single", "")]:
            vals = []
            for c in cols:
                v = row[c][key]
                if key == "mem":
                    v = round(v / 1024.0, 1)
                vals.append(v if isinstance(v, str) else fmt(v, unit))
            md.append(f"| {label} | " + " | ".join(vals) + " |")
        if seed_name:
            sd = SEED[seed_name]
            md.append(f"\nSeed ({seed_name}, {sd['tris']:,} triangles): " + "; ".join(
                f"{c.upper()} trav1 {sd['trav1'][i]} s, constr {sd['constr'][i]} s, mem {sd['mem'][i]} kB "
                f"({sd['mem'][i] * 1000 / sd['tris']:.1f} B/tri)" for i, c in enumerate(SEED_COLS)) + ".\n")
            # Ratios comparable across machines.
            def ours(c, k):
                return row.get(c, {}).get(k)
            def seed(c, k):
                return sd[k][SEED_COLS.index(c)]
            for num, den, k in [("sg", "bvh", "trav1"), ("sg-sah", "bvh", "trav1"), ("lsg", "bvh", "trav1"),
                                ("lsg-sah", "bvh", "trav1"), ("kd", "bvh", "trav1"), ("sg", "bvh", "trav2"),
                                ("sg-sah", "bvh", "mem"), ("sg", "bvh", "mem"), ("lsg", "bvh", "mem"),
                                ("sg-sah", "kd", "constr"), ("sg", "kd", "constr"), ("lsg", "bvh", "constr")]:
                ratio_rows.append((scene, f"{num.upper()}/{den.upper()} {k}", ratio(ours(num, k), ours(den, k)),
                                   ratio(seed(num, k), seed(den, k))))
        # Appendix VI and VII from the statistics records.
        if stats:
            md.append("\nCounters (statistics build, primary + shadow rays, single-ray kernels; sa = surface-area "
                      "metric, sah = normalised SAH cost):\n")
            md.append("| accel | sa | sah | pit | tin | tln | push | pop | stack MB | node MB |")
            md.append("|---|---|---|---|---|---|---|---|---|---|")
            for c in cols:
                rs = [r for r in stats if r["accel"] == c and "pit" in r]
                if not rs:
                    continue
                tot = {k: sum(r[k] for r in rs) for k in ["pit", "tin", "tln", "push", "pop", "stack_bytes",
                                                          "node_bytes"]}
                md.append(f"| {c.upper()} | {rs[0]['surface_area']:.6g} | {rs[0]['sah_cost']:.4g} | {tot['pit']:,} | "
                          f"{tot['tin']:,} | {tot['tln']:,} | {tot['push']:,} | {tot['pop']:,} | "
                          f"{tot['stack_bytes'] / 1e6:.2f} | {tot['node_bytes'] / 1e6:.2f} |")
            if seed_name:
                vi, vii = SEED_VI[seed_name], SEED_VII[seed_name]
                md.append(f"\nSeed {seed_name} (appendix VI, VII): " + "; ".join(
                    f"{c.upper()} sa {vi[i][0]:,} pit {vi[i][1]:,} tin {vi[i][2]:,} tln {vi[i][3]:,}"
                    for i, c in enumerate(SEED_COLS[:4])) + "; " + "; ".join(
                    f"{c.upper()} push {vii[i][0]:,} pop {vii[i][1]:,} stack {vii[i][2]} MB node {vii[i][3]} MB"
                    for i, c in enumerate(SEED_COLS[:4] + ["bvh"])) + ".\n")
        per_ray_counters(md, rec, cols)
        plot_bars(a.out, scene, cols, row)
        if plot_memory_time(a.out, scene, cols, row):
            md.append(f"\nMemory against time: [plots/{scene}-memory-time.png](plots/{scene}-memory-time.png) "
                      "(x bytes per triangle, y nanoseconds per ray = 1000 / Mrays/s; primary single, primary "
                      "packet, diffuse single; every structure and Embree).\n")

    paired_table(md, a.inp, a.out)
    bounded_paired_table(md, a.inp)

    if ratio_rows:
        md.append("\n## Ratios against the seed (machine-independent)\n")
        md.append("| scene | ratio | ours | seed |")
        md.append("|---|---|---|---|")
        for scene, name, o, s in ratio_rows:
            md.append(f"| {scene} | {name} | {fmt(o)} | {fmt(s)} |")

    # GPU figures, or why there are none (the benchmark specification asks for them).
    devices = [r["device"] for r in allrec if r.get("device")]
    listed = []
    dev_file = os.path.join(a.inp, "devices.txt")
    if os.path.exists(dev_file):
        with open(dev_file) as f:
            listed = [line.strip() for line in f if line.strip()]
    # A listed line reads "N: platform / device name [TYPE] version ...".
    gpu_names = [d.split(" / ", 1)[-1].split(" [")[0] for d in listed if "[GPU]" in d]
    on_gpu = any(name and any(name in dev for dev in devices) for name in gpu_names)
    md.append("\n## GPU\n")
    if on_gpu:
        md.append("The figures above were measured on the GPU named in the Machine line.\n")
    else:
        md.append("**Not measured.** Every figure above comes from the OpenCL device named in the Machine line "
                  "(a CPU). " + ("The OpenCL platforms of that machine listed: " + "; ".join(f"`{d}`" for d in listed)
                                 + ". " if listed else "") +
                  "The kernels are plain OpenCL 1.2 C and `sgrt bench --device N` runs them on any platform the ICD "
                  "loader finds; on a machine with a GPU, `scripts/bench-seed.sh --device N` (N from "
                  "`sgrt info --devices`) fills these tables for it.\n")

    depth = os.path.join(a.inp, "depth.txt")
    if os.path.exists(depth):
        md.append("\n## Appendix VIII: SG (uniform) memory against depth\n")
        md.append("| scene | depth 4 | depth 11 | depth 18 | seed (4, 11, 18) |")
        md.append("|---|---|---|---|---|")
        per = {}
        with open(depth) as f:
            for line in f:
                parts = line.split()
                if len(parts) >= 3:
                    per.setdefault(parts[0], {})[parts[1]] = (f"{int(parts[2]) / 1024:.0f} KiB"
                                                              if parts[2].isdigit() else " ".join(parts[2:])[:80])
        for scene, seed_name in SCENES:
            if scene in per:
                sv = SEED_VIII.get(seed_name or "", ())
                md.append(f"| {scene} | " + " | ".join(per[scene].get(d, "n/m") for d in ("4", "11", "18")) +
                          " | " + (", ".join(f"{v} kB" if v else "> 1,500,000 kB" for v in sv) if sv else "-") + " |")
        plot_depth(a.out, per)

    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump(allrec, f, indent=1)
    print(f"results: wrote {os.path.join(a.out, 'results.md')}")


PAIRED = [("primary", "packet", "packet16", "BVH packet / Embree packet16, primary"),
          ("primary", "single", "single", "BVH / Embree single, primary"),
          ("diffuse", "single", "single", "BVH / Embree single, diffuse")]


def paired_table(md, inp, out):
    """The paired comparison of scripts/bench-seed.sh (records in
    <in>/paired/<scene>.p<k>.json, BVH and Embree of one process on the same
    rays): per process the ratio of Mrays/s (Embree's median time over the
    BVH's), then the median over the processes, with the smallest and
    largest ratio; every process's ratio in <out>/results-paired.json."""
    rows = []
    for scene, _ in SCENES:
        files = sorted(glob.glob(os.path.join(inp, "paired", scene + ".p*.json")))
        ratios = [[] for _ in PAIRED]
        for p in files:
            rec = load(p)
            for k, (mode, kb, ke, _) in enumerate(PAIRED):
                b, e = pick(rec, "bvh", mode, kb), pick(rec, "embree", mode, ke)
                if b and e and b["kernel_s_median"] > 0:
                    ratios[k].append(e["kernel_s_median"] / b["kernel_s_median"])
        if files:
            rows.append((scene, len(files), ratios))
    if not rows:
        # no paired records: no table, and no file left from an earlier run
        stale = os.path.join(out, "results-paired.json")
        if os.path.exists(stale):
            os.remove(stale)
        return
    md.append("\n## BVH against Embree, paired (the baselines' targets)\n")
    md.append("BVH and Embree timed in one process seconds apart (`sgrt bench --accel bvh,embree --runs 5`), "
              "so that the machine's drift between them cancels; each cell: the median over the processes of "
              "the ratio of Mrays/s (Embree's median time over the BVH's), smallest and largest in brackets. "
              "Targets: packet >= 1, single primary >= 0.67, single diffuse >= 0.5.\n")
    md.append("| scene | processes | " + " | ".join(p[3] for p in PAIRED) + " |")
    md.append("|---" * (len(PAIRED) + 2) + "|")
    for scene, n, ratios in rows:
        cells = [f"{statistics.median(v):.3f} ({min(v):.3f}, {max(v):.3f})" if v else "n/m" for v in ratios]
        md.append(f"| {scene} | {n} | " + " | ".join(cells) + " |")
    with open(os.path.join(out, "results-paired.json"), "w") as f:
        json.dump({scene: {p[3]: v for p, v in zip(PAIRED, ratios)} for scene, _, ratios in rows}, f, indent=1)


def per_ray_counters(md, rec, cols):
    """Counters per primary ray of the single-ray kernels (the statistics
    build's totals over the primary ray set divided by its rays) for the
    bounded variants beside SG-SAH and the BVH."""
    show = [c for c in ["sg-sah"] + BOUNDED + ["bvh"] if c in cols]
    if not any(c in cols for c in BOUNDED):
        return
    rows = []
    for c in show:
        r = next((r for r in rec if r["accel"] == c and r["mode"] == "primary" and r["kernel"] == "single"
                  and "pit" in r), None)
        if r and r.get("rays"):
            n = r["rays"]
            rows.append(f"| {c.upper()} | " + " | ".join(f"{r[k] / n:.2f}" for k in
                        ["pit", "tin", "tln", "push", "pop"]) + f" | {r['node_bytes'] / n:.1f} | "
                        f"{r['stack_bytes'] / n:.1f} |")
    if rows:
        md.append("\nCounters per primary ray (single-ray kernels, statistics build):\n")
        md.append("| accel | pit | tin | tln | push | pop | node B | stack B |")
        md.append("|---|---|---|---|---|---|---|---|")
        md.extend(rows)


def bounded_paired_table(md, inp):
    """scripts/bench-pair.sh records (<in>/pair-*.jsonl: a bounded variant
    and the BVH timed in one process, rounds of processes): per scene, mode
    and kernel the median over the processes of the ratio of Mrays/s, with
    the smallest and largest, and the bytes per triangle of both."""
    recs = []
    for p in sorted(glob.glob(os.path.join(inp, "pair-*.jsonl"))):
        with open(p) as f:
            recs += [json.loads(line) for line in f if line.strip()]
    if not recs:
        return
    by = {}
    for r in recs:
        by.setdefault((r["pair_build"], r["scene"], r["mode"], r["kernel"], r["pair_round"]), {})[r["accel"]] = r
    cells = {}
    for (b, sc, mode, kern, _), d in by.items():
        for c in BOUNDED:
            if c in d and "bvh" in d and "mrays_per_s" in d[c] and "mrays_per_s" in d["bvh"]:
                cells.setdefault((c, sc, mode, kern), []).append(d)
    if not cells:
        return
    dev = sorted({r.get("device", "?") for r in recs})
    loads = [r["pair_load"] for r in recs if "pair_load" in r]
    md.append("\n## Bounded variants against the BVH, paired\n")
    md.append("Each process (`scripts/bench-pair.sh`) builds and times the variant and the BVH one after the other "
              "on the same rays; a cell is the median over the processes of the ratio of Mrays/s (variant / BVH) "
              "with the smallest and largest in brackets. Target (docs/experiments.md \"Bounded cells\"): >= 0.9 "
              "on primary rays for both kernels and >= 0.8 on diffuse single rays, at <= 0.6 of the BVH's bytes "
              f"per triangle. Device: {', '.join(dev)}; load average (1 min) at the processes' starts "
              f"{min(loads):.2f} to {max(loads):.2f}.\n" if loads else "")
    md.append("| accel | scene | processes | primary single | primary packet | diffuse single | B/tri (variant / BVH) |")
    md.append("|---|---|---|---|---|---|---|")
    keys = sorted({(c, sc) for (c, sc, _, _) in cells})
    for c, sc in keys:
        out, n, bpt = [], 0, "n/m"
        for mode, kern in [("primary", "single"), ("primary", "packet"), ("diffuse", "single")]:
            v = cells.get((c, sc, mode, kern), [])
            if not v:
                out.append("n/m")
                continue
            n = max(n, len(v))
            rt = [d[c]["mrays_per_s"] / d["bvh"]["mrays_per_s"] for d in v]
            out.append(f"{statistics.median(rt):.3f} ({min(rt):.3f}, {max(rt):.3f})")
            t = v[0][c]["triangles"]
            bpt = f"{v[0][c]['mem_bytes'] / t:.2f} / {v[0]['bvh']['mem_bytes'] / t:.2f}"
        name = os.path.basename(sc).replace(".json", "")
        md.append(f"| {c.upper()} | {name} | {n} | " + " | ".join(out) + f" | {bpt} |")


def plot_memory_time(out, scene, cols, row):
    """Memory against time per scene: x bytes per triangle (log), y ns per
    ray (1000 / Mrays/s), one colour per structure, one marker per figure."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = plt.get_cmap("tab10")
    drawn = False
    for i, c in enumerate(cols):
        x = row[c]["bpt"]
        if not isinstance(x, (int, float)) or x <= 0:
            continue
        for key, marker, label in [("prim1", "o", "primary single"), ("primP", "s", "primary packet"),
                                   ("diff1", "^", "diffuse single")]:
            v = row[c][key]
            if isinstance(v, (int, float)) and v > 0:
                ax.scatter([x], [1000.0 / v], color=colours(i % 10), marker=marker,
                           label=f"{c.upper()} {label}")
                drawn = True
        ys = [1000.0 / row[c][k] for k in ("prim1", "primP", "diff1") if isinstance(row[c][k], (int, float))
              and row[c][k] > 0]
        if ys:
            ax.annotate(c.upper(), (x, max(ys)), textcoords="offset points", xytext=(4, 4), fontsize=7)
    if not drawn:
        plt.close(fig)
        return False
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("bytes per triangle (nodes + indices + planes)")
    ax.set_ylabel("ns per ray (1000 / Mrays/s)")
    ax.set_title(f"{scene}: memory against time (o primary single, s primary packet, ^ diffuse single)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "plots", f"{scene}-memory-time.png"), dpi=90)
    plt.close(fig)
    return True


def plot_bars(out, scene, cols, row):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.5))
    for ax, key, label in zip(axes, ["trav1", "constr", "bpt"], ["trav1 (s)", "construction (s)", "bytes / triangle"]):
        xs = [c for c in cols if isinstance(row[c][key], (int, float))]
        ax.bar([c.upper() for c in xs], [row[c][key] for c in xs], color="#4a7ab5")
        ax.set_title(label)
        ax.tick_params(axis="x", rotation=45)
    fig.suptitle(scene)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "plots", f"{scene}.png"), dpi=90)
    plt.close(fig)


def plot_depth(out, per):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for scene, vals in per.items():
        pts = [(int(d), float(v.split()[0])) for d, v in vals.items() if v.endswith("KiB")]
        if pts:
            pts.sort()
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=scene)
    ax.set_yscale("log")
    ax.set_xlabel("SG depth")
    ax.set_ylabel("memory (KiB)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "plots", "sg-memory-depth.png"), dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
