"""make bench: caustab plan's predicted time against the wall time of the
build it predicts, for every propagator and output format (medians of RUNS
whole processes), and the median ratio over the sweep. Writes
out/bench/plan.csv; a ratio outside [1/1.5, 1.5] is flagged, not fatal: a
shared machine's timings belong in a benchmark, never in make test.
Usage: bench_plan.py CAUSTAB OUTDIR [RUNS]"""
import json, os, statistics, subprocess, sys, tempfile, time


def wall(cmd):
    t0 = time.monotonic()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.monotonic() - t0


def main():
    ct, outdir = sys.argv[1], sys.argv[2]
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    common = ["--size", "384", "--depths", "0.05:1.5:48"]
    methods = (("beam", []), ("ray", ["--propagator", "ray"]), ("asm", ["--propagator", "asm"]),
               ("fresnel", ["--propagator", "fresnel"]), ("stam96", ["--preset", "stam96"]))
    rows = ["method,format,predicted_seconds,median_wall_seconds,ratio,within_1.5x"]
    ratios = []
    with tempfile.TemporaryDirectory() as t:
        for method, margs in methods:
            for fmt in ("npy", "exr", "vdb", "df3", "png"):
                out = os.path.join(t, "t." + fmt)
                plan = json.loads(subprocess.run([ct, "plan", *common, *margs, "-o", out, "--json"],
                                                 capture_output=True, text=True, check=True).stdout)
                build = [ct, "build", "--quiet", *common, *margs, "-o", out]
                wall(build)  # warm: wisdom, page cache
                w = statistics.median(wall(build) for _ in range(runs))
                r = plan["predicted_seconds"] / w
                ratios.append(r)
                rows.append("%s,%s,%.3f,%.3f,%.2f,%s" % (method, fmt, plan["predicted_seconds"], w, r,
                                                         "yes" if 1 / 1.5 <= r <= 1.5 else "NO"))
    rows.append("median,all,,,%.2f,%d of %d within 1.5x" % (statistics.median(ratios),
                                                           sum(1 / 1.5 <= r <= 1.5 for r in ratios), len(ratios)))
    with open(os.path.join(outdir, "plan.csv"), "w") as f:
        f.write("\n".join(rows) + "\n")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
