#!/usr/bin/env python3
"""Summarises a Google Benchmark JSON file: medians over repetitions and the ratios the
issues ask for, each against a baseline measured in the same run.

The pose ratios are against OpenCV's strong solvers, SQPnP and IPPE. OpenCV 4.6's
SOLVEPNP_P3P gives gross errors on a fraction of exact problems (its validity row says how
many), so the ratio against it is kept for issue 2's target but says little alone.

Usage: bench_report.py FILE.json [--cpu]   (--cpu: the benchmark thread's CPU time instead of
wall time, for a machine shared with other work; the estimator is single-threaded, but
OpenCV's colour conversions in BM_OpenCvPipeline are not, so its CPU time understates it)"""
import json
import statistics
import sys

NAN = float("nan")
COUNTERS = ("valid", "gross", "pos_err_mm", "markers", "found", "tags")
NOISE = 300  # the pose benchmarks' noisy variant, milli-pixels (bench/estimator_bench.cpp)
SOLVEPNP = {2: "SOLVEPNP_P3P", 5: "SOLVEPNP_AP3P", 6: "SOLVEPNP_IPPE", 8: "SOLVEPNP_SQPNP"}


def pnp(method, noise):
    return "BM_SolvePnP/method:%d/noise_mpx:%d" % (method, noise)


def p4p(noise):
    return "BM_P4P/noise_mpx:%d" % noise


def load(path, key):
    with open(path) as f:
        data = json.load(f)
    unit = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
    runs = {}  # run name -> times of its repetitions (microseconds)
    counters = {}
    medians = {}
    for b in data["benchmarks"]:
        name = b.get("run_name", b["name"])
        t = b[key] * unit[b.get("time_unit", "ns")]
        if b.get("run_type", "iteration") == "iteration":
            runs.setdefault(name, []).append(t)
            counters[name] = {k: b[k] for k in COUNTERS if k in b}
        elif b.get("aggregate_name") == "median":
            medians[name] = t
    # Without --benchmark_repetitions there are no aggregates: the median of what ran.
    med = {name: medians.get(name, statistics.median(ts)) for name, ts in runs.items()}
    return data["context"], runs, med, counters


def main(path, key="real_time"):
    ctx, runs, med, counters = load(path, key)
    reps = max((len(ts) for ts in runs.values()), default=0)
    print("## Benchmarks (medians of %d repetitions, %s)" % (
        reps, "CPU time" if key == "cpu_time" else "wall time"))
    print()
    print("Machine: %d CPUs at %s MHz, %s; library build type %s; date %s" % (
        ctx.get("num_cpus", 0), ctx.get("mhz_per_cpu", "?"), ctx.get("host_name", "?"),
        ctx.get("library_build_type", "?"), ctx.get("date", "?")))
    print()
    print("| benchmark | median (us) | counters |")
    print("|---|---|---|")
    for name, t in sorted(med.items()):  # interleaved runs come in random order
        c = ", ".join("%s=%.4g" % kv for kv in sorted(counters[name].items()))
        print("| %s | %.3f | %s |" % (name, t, c))
    print()

    def ratio(slow, fast):
        if slow in med and fast in med and med[fast] > 0:
            return med[slow] / med[fast]
        return NAN

    def counter(name, key):
        return counters.get(name, {}).get(key, NAN)

    def pct(name, key="valid"):
        return "%.2f %%" % (100.0 * counter(name, key))

    print("| target | measured | goal |")
    print("|---|---|---|")
    rows = [
        ("detection VGA, pattern at 1.6 m", "%.1f us" % med.get("BM_Detect/640", NAN), "<= 100 us"),
        ("detection vs plain OpenCV pipeline (VGA)",
         "%.1fx faster" % ratio("BM_OpenCvPipeline/640", "BM_Detect/640"), ">= 20x"),
        ("P3P solve (%g px noise)" % (NOISE / 1000.0),
         "%.3f us" % med.get("BM_P3P/noise_mpx:%d" % NOISE, NAN), "<= 0.3 us"),
        ("full P4P (%g px noise)" % (NOISE / 1000.0), "%.3f us" % med.get(p4p(NOISE), NAN),
         "<= 2 us"),
    ]
    for noise in (NOISE, 0):
        label = "%g px noise" % (NOISE / 1000.0) if noise else "exact"
        for method in (8, 6):
            rows.append(("P4P vs %s, %s" % (SOLVEPNP[method], label),
                         "%.1fx faster" % ratio(pnp(method, noise), p4p(noise)), "(no target)"))
    rows.append(("P4P vs SOLVEPNP_P3P, %g px noise (a weak baseline: see its validity)"
                 % (NOISE / 1000.0),
                 "%.1fx faster" % ratio(pnp(2, NOISE), p4p(NOISE)), ">= 10x"))
    for noise in (0, NOISE):
        label = ("exact data, within 1 mm" if noise == 0
                 else "%g px noise, within 10 cm" % (NOISE / 1000.0))
        rows.append(("valid poses, %s: P4P / SQPnP / IPPE / SOLVEPNP_P3P" % label,
                     " / ".join([pct(p4p(noise))] + [pct(pnp(m, noise)) for m in (8, 6, 2)]),
                     "P4P 100 %" if noise == 0 else "(no target)"))
    rows.append(("gross errors (> 10 cm or none) on exact data: P4P / SQPnP / IPPE / "
                 "SOLVEPNP_P3P",
                 " / ".join([pct(p4p(0), "gross")] + [pct(pnp(m, 0), "gross") for m in (8, 6, 2)]),
                 "P4P 0 %"))
    rows.append(("mean position error, %g px noise: P4P / SQPnP / IPPE" % (NOISE / 1000.0),
                 " / ".join("%.1f mm" % counter(n, "pos_err_mm")
                            for n in (p4p(NOISE), pnp(8, NOISE), pnp(6, NOISE))),
                 "P4P <= each"))
    rows += [
        ("detect + pose vs AprilTag (VGA)",
         "%.1fx faster" % ratio("BM_AprilTag/640", "BM_DetectAndPose/640"), ">= 50x"),
        ("detect + pose vs AprilTag (1080p)",
         "%.1fx faster" % ratio("BM_AprilTag/1920", "BM_DetectAndPose/1920"), "(no target)"),
    ]
    for r in rows:
        if "nan" not in r[1]:  # a filtered run lacks some benchmarks
            print("| %s | %s | %s |" % r)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--cpu"]
    main(args[0], "cpu_time" if "--cpu" in sys.argv[1:] else "real_time")
