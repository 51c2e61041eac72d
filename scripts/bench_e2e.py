#!/usr/bin/env python3
"""make bench: whole processes, end to end (issue 14's targets).

Every figure is the median wall time of whole processes (start-up, set-up,
compute, encoding, writing and fsync included), outputs on /dev/shm so the
disk is not what is measured; ratios are taken pair by pair from runs that
alternate A B A B, so a machine whose speed drifts still gives a fair ratio.

  outputs.csv  N = 512, 64 depths, 2 threads: each output alone and all five,
               against the .npy-only build (Stam's asm and the default beam)
  startup.csv  caustab --help against a C hello-world linked with FFTW
  e2e.csv      caustab slice against the table build it replaces (N = 512,
               256 depths, one thread); 2 threads against 1 (1024^2 x 64)
  refine.csv   the refined default beam against --rays 1 (issue 30's targets:
               <= 1.2x on caustab's default ocean at N = 512, <= 6x on a rough
               map at N = 256), per added slice over 0.15 .. 2.5 m, one thread,
               the sun's disk included: (T(64 depths) - T(16)) / 48 of whole
               processes, and the set-up's extra (T(1) - T(1) of --rays 1)

usage: bench_e2e.py CAUSTAB OUTDIR RUNS
"""
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def wall(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit("bench_e2e: %s failed: %s" % (" ".join(cmd), r.stderr.strip()))
    return dt


def paired(a, b, runs, clean=None):
    """Median wall of a, of b, and the median of the pairwise ratios a/b."""
    ta, tb, ratios = [], [], []
    wall(a), wall(b)  # warm: wisdom, page cache
    for _ in range(runs):
        if clean: clean()
        x = wall(a)
        if clean: clean()
        y = wall(b)
        ta.append(x), tb.append(y), ratios.append(x / y)
    return statistics.median(ta), statistics.median(tb), statistics.median(ratios)


def du(d, stem):
    return sum(os.path.getsize(os.path.join(d, f)) for f in os.listdir(d) if f.startswith(stem + "."))


def refine(ct, outdir, runs, shm, clean):
    rough = os.path.join(shm, "..", "caustab_bench_rough.npy")
    here = os.path.dirname(os.path.abspath(__file__))
    subprocess.run(["/usr/bin/python3", "-c", "import sys; sys.path.insert(0, %r); import rough, numpy as np; "
                    "np.save(%r, rough.rough_map(1))" % (os.path.join(here, "..", "tests"), rough)], check=True)
    rows = ["surface,n,default_ms_per_slice,rays1_ms_per_slice,x_rays1,setup_extra_seconds,target"]
    for name, n, args, target in (("default ocean", 512, [], 1.2), ("rough map", 256, ["--heightmap", rough, "--tile", "1"], 6)):
        def cmd(depths, extra):
            return [ct, "build", "--threads", "1", "--quiet", *args, *extra, "--depths", "0.15:2.5:%d" % depths,
                    "-o", os.path.join(shm, "r.npy")]
        t = {}
        for label, extra in (("default", []), ("rays1", ["--rays", "1"])):
            a64, a16, _ = paired(cmd(64, extra), cmd(16, extra), runs, clean)
            t[label] = (a64 - a16) / 48
            t[label + "1"] = statistics.median(wall(cmd(1, extra)) for _ in range(runs))
        ratio = t["default"] / t["rays1"]
        rows.append("%s,%d,%.2f,%.2f,%.2f,%.3f,%g" % (name, n, 1e3 * t["default"], 1e3 * t["rays1"], ratio,
                                                      t["default1"] - t["rays11"], target))
        print("# refined default vs --rays 1, %s (N %d): %.2f ms vs %.2f ms per added slice: %.2fx (target <= %gx); "
              "set-up %.3f s more" % (name, n, 1e3 * t["default"], 1e3 * t["rays1"], ratio, target,
                                      t["default1"] - t["rays11"]))
    os.remove(rough)
    open(os.path.join(outdir, "refine.csv"), "w").write("\n".join(rows) + "\n")


def main():
    ct, outdir, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
    shm = tempfile.mkdtemp(dir="/dev/shm" if os.path.isdir("/dev/shm") else None)

    def clean():
        for f in os.listdir(shm):
            p = os.path.join(shm, f)
            shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)

    try:
        rows = ["method,output,seconds,npy_seconds,x_npy,bytes"]
        outputs = [("npy", ["a.npy"]), ("exr FLOAT", ["a.exr"]), ("exr HALF", ["a.exr", "--exr-half"]),
                   ("exr FLOAT zip", ["a.exr", "--exr-compression", "zip"]), ("vdb", ["a.vdb"]),
                   ("df3", ["a.df3"]), ("png", ["a.png"]),
                   ("all five", ["a.npy", "a.exr", "a.vdb", "b.df3", "a.png"])]
        for method, margs in (("asm (stam96)", ["--preset", "stam96"]), ("beam (default)", [])):
            base = [ct, "build", *margs, "--size", "512", "--depths", "0.05:2.5:64", "--threads", "2", "--quiet"]
            npy = base + ["-o", os.path.join(shm, "n.npy")]
            for name, spec in outputs:
                files = [f for f in spec if not f.startswith("-") and "." in f]
                flags = [f for f in spec if f not in files]
                cmd = base + flags + [x for f in files for x in ("-o", os.path.join(shm, f))]
                a, b, r = paired(cmd, npy, runs, clean)
                wall(cmd)
                size = sum(du(shm, stem) for stem in {os.path.splitext(f)[0] for f in files})
                rows.append("%s,%s,%.3f,%.3f,%.2f,%d" % (method, name, a, b, r, size))
                print("# %-15s %-14s %.3f s vs .npy %.3f s: %.2fx, %d bytes" % (method, name, a, b, r, size))
                clean()
            if "--quick" in sys.argv: break
        open(os.path.join(outdir, "outputs.csv"), "w").write("\n".join(rows) + "\n")

        hello = os.path.join(shm, "hello")
        src = hello + ".c"
        open(src, "w").write('#include <fftw3.h>\n#include <stdio.h>\nint main(int c, char **v) { (void)v;'
                             ' if (c > 9) fftwf_plan_dft_1d(4, 0, 0, 0, 0); puts("hello"); return 0; }\n')
        subprocess.run(["cc", "-O2", src, "-lfftw3f", "-lfftw3", "-lm", "-o", hello], check=True)
        a, b, r = paired([ct, "--help"], [hello], max(runs, 9))
        open(os.path.join(outdir, "startup.csv"), "w").write(
            "what,seconds,hello_seconds,x_hello\ncaustab --help,%.4f,%.4f,%.2f\n" % (a, b, r))
        print("# caustab --help %.4f s vs a C hello-world with FFTW %.4f s: %.2fx" % (a, b, r))

        rows = ["what,a_seconds,b_seconds,ratio_b_over_a"]
        wave = ["--propagator", "asm", "--sun", "0", "--threads", "1", "--depths", "0:2:256", "--quiet"]
        a, b, r = paired([ct, "slice", *wave, "--y", "0.30078125", "-o", os.path.join(shm, "s.npy")],
                         [ct, "build", *wave, "-o", os.path.join(shm, "t.npy")], runs, clean)
        rows.append("caustab slice vs build (N 512 256 depths 1 thread),%.3f,%.3f,%.2f" % (a, b, 1 / r))
        print("# caustab slice %.3f s, the table build %.3f s: slice %.2fx faster" % (a, b, 1 / r))
        big = [ct, "build", "--preset", "stam96", "--size", "1024", "--depths", "0.05:2.5:64", "--quiet",
               "-o", os.path.join(shm, "b.npy")]
        a, b, r = paired(big + ["--threads", "2"], big + ["--threads", "1"], runs, clean)
        rows.append("2 threads vs 1 (1024^2 x 64 npy stam96),%.3f,%.3f,%.2f" % (a, b, 1 / r))
        print("# 1024^2 x 64: 2 threads %.3f s, 1 thread %.3f s: %.2fx" % (a, b, 1 / r))
        beam = [ct, "build", "--size", "1024", "--depths", "0.05:2.5:64", "--quiet", "-o", os.path.join(shm, "b.npy")]
        a, b, r = paired(beam + ["--threads", "2"], beam + ["--threads", "1"], runs, clean)
        rows.append("2 threads vs 1 (1024^2 x 64 npy beam),%.3f,%.3f,%.2f" % (a, b, 1 / r))
        print("# 1024^2 x 64 beam: 2 threads %.3f s, 1 thread %.3f s: %.2fx" % (a, b, 1 / r))
        open(os.path.join(outdir, "e2e.csv"), "w").write("\n".join(rows) + "\n")
        refine(ct, outdir, runs, shm, clean)
    finally:
        shutil.rmtree(shm, ignore_errors=True)


if __name__ == "__main__":
    main()
