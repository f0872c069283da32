#!/usr/bin/env python3
"""Summarises a Google Benchmark JSON file: medians over repetitions and the ratios the
issues ask for, each against a baseline measured in the same run."""
import json
import sys


def main(path):
    with open(path) as f:
        data = json.load(f)
    med = {}
    counters = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median":
            name = b["run_name"]
            unit = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b.get("time_unit", "ns")]
            med[name] = b["real_time"] * unit  # microseconds
            counters[name] = {k: v for k, v in b.items()
                              if k in ("pos_err_mm", "markers", "found", "tags")}
    ctx = data["context"]
    print("## Benchmarks (medians of %s repetitions)" % len(
        [b for b in data["benchmarks"] if b.get("run_type") == "iteration"
         and b["run_name"] == next(iter(med), "")]))
    print()
    print("Machine: %d CPUs at %s MHz, %s; library build type %s; date %s" % (
        ctx.get("num_cpus", 0), ctx.get("mhz_per_cpu", "?"), ctx.get("host_name", "?"),
        ctx.get("library_build_type", "?"), ctx.get("date", "?")))
    print()
    print("| benchmark | median (us) | counters |")
    print("|---|---|---|")
    for name, t in sorted(med.items()):  # interleaved runs come in random order
        c = ", ".join("%s=%.3g" % kv for kv in counters[name].items())
        print("| %s | %.3f | %s |" % (name, t, c))
    print()

    def ratio(slow, fast):
        if slow in med and fast in med and med[fast] > 0:
            return med[slow] / med[fast]
        return float("nan")

    print("| target | measured | goal |")
    print("|---|---|---|")
    rows = [
        ("detection VGA, pattern at 1.6 m", "%.1f us" % med.get("BM_Detect/640", float("nan")), "<= 100 us"),
        ("detection vs plain OpenCV pipeline (VGA)", "%.1fx faster" % ratio("BM_OpenCvPipeline/640", "BM_Detect/640"), ">= 20x"),
        ("P3P solve", "%.3f us" % med.get("BM_P3P", float("nan")), "<= 0.3 us"),
        ("full P4P", "%.3f us" % med.get("BM_P4P", float("nan")), "<= 2 us"),
        ("P4P vs cv::solvePnP SOLVEPNP_P3P", "%.1fx faster" % ratio("BM_SolvePnP/method:2", "BM_P4P"), ">= 10x"),
        ("detect + pose vs AprilTag (VGA)", "%.1fx faster" % ratio("BM_AprilTag/640", "BM_DetectAndPose/640"), ">= 50x"),
        ("detect + pose vs AprilTag (1080p)", "%.1fx faster" % ratio("BM_AprilTag/1920", "BM_DetectAndPose/1920"), "(no target)"),
    ]
    p4p_err = counters.get("BM_P4P", {}).get("pos_err_mm")
    p3p_err = counters.get("BM_SolvePnP/method:2", {}).get("pos_err_mm")
    if p4p_err is not None and p3p_err is not None:
        rows.append(("P4P position error vs SOLVEPNP_P3P (0.3 px noise)",
                     "%.2f mm vs %.2f mm" % (p4p_err, p3p_err), "equal or smaller"))
    for r in rows:
        print("| %s | %s | %s |" % r)


if __name__ == "__main__":
    main(sys.argv[1])
