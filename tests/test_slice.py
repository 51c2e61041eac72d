"""caustab slice: one vertical slice without the table.

The slice must equal the corresponding row (--y) or column (--x) of the
full table built by caustab build (ASM and Fresnel, float and double, odd
N); --y outside the tile wraps (the tile is periodic, as documented); bad
values are refused; .exr and .png slices are depths x N images; the gnuplot
plots are produced. Prints PASS/FAIL lines.
"""
import os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, ROOT, check, status


def ct(*args):
    return subprocess.run([CT, *args, "--quiet"], capture_output=True, text=True)


def rel(a, b):
    return float(np.linalg.norm((a - b).ravel()) / np.linalg.norm(b.ravel()))


def main():
    t = tempfile.mkdtemp()
    for n, prop, prec, tol in ((128, "asm", "float", 1e-5), (128, "fresnel", "double", 1e-11),
                               (127, "asm", "double", 1e-11), (127, "fresnel", "float", 1e-5)):
        common = ["--size", str(n), "--depths", "0:1.5:12", "--propagator", prop, "--precision", prec]
        ct("build", *common, "-o", t + "/tab.npy")
        j, i = n // 3, n // 5
        ct("slice", *common, "--y", repr(j / n), "-o", t + "/row.npy")
        ct("slice", *common, "--x", repr(i / n), "-o", t + "/col.npy")
        tab, row, col = np.load(t + "/tab.npy"), np.load(t + "/row.npy"), np.load(t + "/col.npy")
        e1, e2 = rel(row, tab[:, j, :]), rel(col, tab[:, :, i])
        print("# N = %d %s %s: slice vs table row %.3g, column %.3g" % (n, prop, prec, e1, e2))
        check(row.shape == (12, n) and e1 <= tol and e2 <= tol,
              "slice equals the table's row and column (N = %d, %s, %s)" % (n, prop, prec), "%.3g %.3g" % (e1, e2))

    common = ["--size", "64", "--depths", "0.1:1:5"]
    ct("slice", *common, "--y", "0.3", "-o", t + "/a.npy")
    ct("slice", *common, "--y", "2.3", "-o", t + "/b.npy")
    ct("slice", *common, "--y", "-0.7", "-o", t + "/c.npy")
    a, b, c = (np.load(t + f) for f in ("/a.npy", "/b.npy", "/c.npy"))
    check(rel(b, a) < 1e-5 and rel(c, a) < 1e-5, "--y wraps with the tile (0.3 = 2.3 = -0.7 on a 1 m tile)",
          "%.3g %.3g" % (rel(b, a), rel(c, a)))

    bad = (("--y nan", ["--y", "nan"], "--y"), ("no line", [], "--y Y"), ("both axes", ["--y", "0.1", "--x", "0.2"], "one of"),
           ("frames", ["--y", "0.1", "--loop", "1", "--frames", "2"], "one frame"),
           ("table format", ["--y", "0.1", "-o", t + "/x.vdb"], "slice format"))
    for name, args, pattern in bad:
        out = [] if "-o" in args else ["-o", t + "/bad.npy"]
        r = ct("slice", *common, *args, *out)
        check(r.returncode == 2 and pattern in r.stderr and not os.path.exists(t + "/bad.npy"),
              "slice refuses %s" % name, (r.returncode, r.stderr))
    r = ct("build", *common, "--y", "0.1", "-o", t + "/bad.npy")
    check(r.returncode == 2 and "slice" in r.stderr, "build refuses --y", r.stderr)

    import OpenImageIO as oiio
    ct("slice", *common, "--y", "0.3", "-o", t + "/s.exr", "-o", t + "/s.png", "-o", t + "/s.npy")
    ok = True
    for f in ("/s.exr", "/s.png"):
        inp = oiio.ImageInput.open(t + f)
        ok = ok and inp is not None and (inp.spec().width, inp.spec().height) == (64, 5)
        if inp and f == "/s.exr":
            px = np.asarray(inp.read_image(0, 0, 0, 1, oiio.FLOAT)).reshape(5, 64)
            ok = ok and np.array_equal(px, np.load(t + "/s.npy"))
        if inp:
            inp.close()
    check(ok, "slice .exr (equal to the .npy) and .png are depths x N images")

    r = subprocess.run(["bash", os.path.join(ROOT, "scripts", "plot.sh"), t + "/s.npy", t + "/plot"],
                       capture_output=True, text=True)
    ok = r.returncode == 0 and all(os.path.getsize(t + f) > 5000 for f in ("/plot.png", "/plot_focus.png"))
    check(ok, "gnuplot slice map and focusing curves are produced", r.stderr)
    r = subprocess.run([CT, "focus", t + "/tab.npy"], capture_output=True, text=True)
    lines = r.stdout.strip().split("\n")
    check(r.returncode == 0 and len(lines) == 13 and lines[0] == "depth_m,mean,max,scintillation"
          and abs(float(lines[1].split(",")[3])) < 1e-5 and float(lines[-1].split(",")[3]) > 0.01,
          "focus: CSV per depth; S^2 = 0 at the surface, > 0 below", r.stdout[:200])
    return status()


if __name__ == "__main__":
    sys.exit(main())
