#!/usr/bin/env python3
"""scripts/error_plot.py — relative MSE against wall time, log-log, one curve per
accel, from the CSV error logs of `sgrt render --reference REF --error-log LOG`
(columns pass,spp,elapsed_s,kernel_s,rmse,rel_mse; docs/pathtrace.md).

usage: error_plot.py [--title T] [--target 0.01[,1e-4...]] [--fit-from-spp 4] -o PLOT.png LABEL=LOG.csv ...

For each curve it prints the least-squares slope of log(rel_mse) against
log(elapsed_s) over the rows with spp >= --fit-from-spp (the first passes
carry one-off costs such as the first launch's work-group compile, and the
reference's own error flattens nothing at these counts), the same slope
against log(spp), and for each --target the time at which rel_mse first
reaches it (interpolated log-log between the two rows around it; "<= t (pass
1)" when the first pass is already below it; "not reached" when the log ends
above it, with the fitted extrapolation in brackets). An unbiased
estimator has slope -1. The plot needs matplotlib; without it the table is
still printed and no PNG is written (exit status 3).
"""
import argparse
import csv
import math
import sys


def read_log(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows.append({k: float(v) for k, v in r.items()})
    if not rows:
        raise SystemExit(f"error_plot: {path}: no rows")
    return rows


def fit(xs, ys):
    """Least-squares slope and intercept of ys against xs."""
    n = len(xs)
    if n < 2:
        return float("nan"), float("nan")
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    if sxx == 0:
        return float("nan"), float("nan")
    b = sxy / sxx
    return b, my - b * mx


def time_to(rows, target):
    """(time, first): the interpolated time rel_mse reaches target; first when pass 1 is below it."""
    prev = None
    for r in rows:
        if r["rel_mse"] <= target:
            if prev is None:
                return r["elapsed_s"], True
            if prev["rel_mse"] <= 0 or r["rel_mse"] <= 0:
                return r["elapsed_s"], False
            # log-log interpolation between prev (above) and r (at or below)
            lt0, lt1 = math.log(prev["elapsed_s"]), math.log(r["elapsed_s"])
            le0, le1 = math.log(prev["rel_mse"]), math.log(r["rel_mse"])
            f = (math.log(target) - le0) / (le1 - le0) if le1 != le0 else 1.0
            return math.exp(lt0 + f * (lt1 - lt0)), False
        prev = r
    return None, False


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", required=True, help="PNG to write")
    ap.add_argument("--title", default="relative MSE against wall time")
    ap.add_argument("--target", default="0.01", help="comma-separated relative MSE targets")
    ap.add_argument("--fit-from-spp", type=float, default=4)
    ap.add_argument("logs", nargs="+", help="LABEL=LOG.csv")
    a = ap.parse_args()
    targets = [float(t) for t in a.target.split(",")]
    curves = []
    for item in a.logs:
        label, _, path = item.partition("=")
        if not path:
            label, path = item.rsplit("/", 1)[-1].rsplit(".", 1)[0], item
        curves.append((label, read_log(path)))

    heads = " | ".join(f"time to rel. MSE {t:g} (s)" for t in targets)
    print(f"| accel | spp | time (s) | final rel. MSE | slope vs time | slope vs spp | {heads} |")
    print("| --- " * (6 + len(targets)) + "|")
    for label, rows in curves:
        use = [r for r in rows if r["spp"] >= a.fit_from_spp and r["rel_mse"] > 0 and r["elapsed_s"] > 0]
        st, it = fit([math.log(r["elapsed_s"]) for r in use], [math.log(r["rel_mse"]) for r in use])
        ss, _ = fit([math.log(r["spp"]) for r in use], [math.log(r["rel_mse"]) for r in use])
        reach = []
        for target in targets:
            t, first = time_to(rows, target)
            if t is not None:
                reach.append(f"<= {t:.3f} (pass 1)" if first else f"{t:.3f}")
            elif st < 0:
                reach.append(f"not reached [fit: {math.exp((math.log(target) - it) / st):.1f}]")
            else:
                reach.append("not reached")
        last = rows[-1]
        print(f"| {label} | {last['spp']:.0f} | {last['elapsed_s']:.3f} | {last['rel_mse']:.5g} | {st:.3f} | {ss:.3f} | "
              + " | ".join(reach) + " |")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("error_plot: matplotlib is not installed (pip install matplotlib, or apt-get install "
              "python3-matplotlib): no PNG written", file=sys.stderr)
        return 3
    fig, ax = plt.subplots(figsize=(7, 5), dpi=110)
    for label, rows in curves:
        ax.loglog([r["elapsed_s"] for r in rows], [r["rel_mse"] for r in rows], marker=".", label=label)
    for target in targets:
        ax.axhline(target, color="grey", linestyle=":", linewidth=1)
    ax.set_xlabel("wall time of the passes (s), error computation excluded")
    ax.set_ylabel("relative MSE  mean((x - r)^2 / (r^2 + 0.01))")
    ax.set_title(a.title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.output)
    print(f"error_plot: wrote {a.output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
