"""caustab slice: one vertical slice without the table.

The slice must equal the corresponding row (--y) or column (--x) of the
full table built by caustab build (ASM and Fresnel, float and double, odd
N); --y outside the tile wraps (the tile is periodic, as documented); bad
values are refused; .exr and .png slices are depths x N images; the gnuplot
plots are produced. Prints PASS/FAIL lines.
"""
import json
import os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, ROOT, check, needs, status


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

    ct("slice", *common, "--y", "0.3", "-o", t + "/s.exr", "-o", t + "/s.png", "-o", t + "/s.npy")
    if needs("slice: its images read back", "OpenImageIO"):
        import OpenImageIO as oiio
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

    if needs("slice: the gnuplot plots", "gnuplot"):
        r = subprocess.run(["bash", os.path.join(ROOT, "scripts", "plot.sh"), t + "/s.npy", t + "/plot"],
                           capture_output=True, text=True)
        ok = r.returncode == 0 and all(os.path.getsize(t + f) > 5000 for f in ("/plot.png", "/plot_focus.png"))
        check(ok, "gnuplot slice map and focusing curves are produced", r.stderr)
        rgb = t + "/cv_rgb.npy"
        subprocess.run([CT, "build", "--quiet", "--size", "32", "--depths", "0.2:2:5", "--channels", "rgb", "-o", rgb],
                       check=True)
        r = subprocess.run(["bash", os.path.join(ROOT, "scripts", "plot.sh"), "--cv", t + "/cv.png", "--aperture",
                            "0.05", t + "/tab.npy", rgb], capture_output=True, text=True)
        size = None
        if r.returncode == 0 and os.path.exists(t + "/cv.png"):
            with open(t + "/cv.png", "rb") as f:
                head = f.read(24)
            size = (int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big"))
        check(size == (900, 560) and os.path.getsize(t + "/cv.png") > 5000,
              "plot.sh --cv: CV against depth, a table and a colour table's channels on one plot", (size, r.stderr))
        r = subprocess.run(["bash", os.path.join(ROOT, "scripts", "plot.sh"), "--cv", t + "/none.png"],
                           capture_output=True, text=True)
        check(r.returncode == 2 and not os.path.exists(t + "/none.png"), "plot.sh --cv without tables is refused",
              r.stderr)
    r = subprocess.run([CT, "focus", t + "/tab.npy"], capture_output=True, text=True)
    lines = r.stdout.strip().split("\n")
    check(r.returncode == 0 and len(lines) == 13 and lines[0] == "depth_m,mean,max,scintillation,cv,above_1_5,above_2"
          and abs(float(lines[1].split(",")[3])) < 1e-5 and float(lines[-1].split(",")[3]) > 0.01,
          "focus: CSV per depth; S^2 = 0 at the surface, > 0 below", r.stdout[:200])
    test_first_focus(t)
    test_lines_of_full_slices(t)
    return status()


def first_max(z, s2):
    """The first local maximum of S^2, the vertex of the parabola through it and its neighbours (NumPy)."""
    for d in range(1, len(s2) - 1):
        if s2[d] > s2[d - 1] and s2[d] >= s2[d + 1]:
            c = np.polyfit(z[d - 1:d + 2], s2[d - 1:d + 2], 2)
            return -c[1] / (2 * c[0])
    return None


def test_first_focus(t):
    """caustab focus --json on a 2D grating: first_focus_m is the S^2 maximum NumPy finds in the same table,
    beyond the geometric onset z_f = n / ((n-1) A K^2); an animation's frames pooled; no sidecar: indices."""
    A, P, n = 0.002, 0.1, 1.333
    zf = n / ((n - 1) * A * (2 * np.pi / P) ** 2)
    grating = os.path.join(t, "grating.npy")
    subprocess.run([CT, "build", "--quiet", "--size", "128", "--surface", "sine", "--sine-dims", "2", "--amplitude",
                    str(A), "--sine-period", str(P), "--depths", "0.05:1.5:59", "-o", grating], check=True)
    table = np.load(grating).astype(np.float64)
    z = np.array(json.load(open(os.path.join(t, "grating.json")))["depths"])
    s2 = (table ** 2).mean(axis=(1, 2)) / table.mean(axis=(1, 2)) ** 2 - 1
    want = first_max(z, s2)
    got = json.loads(subprocess.run([CT, "focus", grating, "--json"], capture_output=True, text=True).stdout)
    print("# 2D grating: geometric onset z_f %.3f m, first S^2 maximum %.4f m (caustab) / %.4f m (NumPy)"
          % (zf, got["first_focus_m"] or -1, want or -1))
    check(want is not None and got["first_focus_m"] is not None and abs(got["first_focus_m"] - want) < 1e-6
          and zf <= got["first_focus_m"] <= 1.6 * zf and len(got["rows"]) == 59 and got["depths_known"],
          "focus --json: first_focus_m is the first S^2 maximum of the table (NumPy), past the onset z_f",
          (got.get("first_focus_m"), want, zf))
    anim = os.path.join(t, "anim.npy")
    subprocess.run([CT, "build", "--quiet", "--size", "64", "--depths", "0.1:1.5:8", "--loop", "2", "--frames", "3",
                    "-o", anim], check=True)
    a = np.load(anim).astype(np.float64)  # (frames, depths, N, N)
    pooled = (a ** 2).mean(axis=(0, 2, 3)) / a.mean(axis=(0, 2, 3)) ** 2 - 1
    got = json.loads(subprocess.run([CT, "focus", anim, "--json"], capture_output=True, text=True).stdout)
    rows = np.array([r["scintillation"] for r in got["rows"]])
    check(got["frames"] == 3 and np.allclose(rows, pooled, rtol=1e-6, atol=1e-9),
          "focus on an animation: S^2 over every frame and pixel of each depth (NumPy)", (rows, pooled))
    bare = os.path.join(t, "bare.npy")
    np.save(bare, table)
    r = subprocess.run([CT, "focus", bare], capture_output=True, text=True)
    check(r.stdout.startswith("depth_index,") and "depth index" in r.stderr,
          "focus without a sidecar labels depths as indices, not meters", r.stdout[:60] + r.stderr)


def test_lines_of_full_slices(t):
    """Lines the spectrum cannot sum. Beams draw of each depth only the rows the line and the sun's disk need (the
    disk summed directly there; along y, rows of the transposed beams): equal to the table's line to float rounding --
    overhead, the sun at 50 degrees (the light drifts), no disk, a steep ocean past its foci (folds, edges across many
    rows), a line by the tile's seam, along y. Others (rays, waves under an oblique sun) are read from each depth's
    full slice, made on --threads threads as a build makes it: the table's line bit for bit. Both the same for 1 and
    2 threads, and a line a quarter pixel off the grid is 0.75 and 0.25 of the two rows (NumPy)."""
    n = 128
    steep = ["--rms-slope", "0.25", "--depths", "0.5:4:10"]
    cases = (("beam, sun's disk", [], "x", 40, 0), ("beam, sun at 50 degrees", ["--sun-elevation", "50"], "x", 40, 0),
             ("beam, point sun", ["--sun", "0"], "x", 40, 0), ("beam, steep ocean", steep, "x", 40, 0),
             ("beam, by the seam", [], "x", 127, 0), ("beam, along y", [], "y", 40, 0),
             ("beam, along y, sun at 50 degrees", ["--sun-elevation", "50", "--sun-azimuth", "70"], "y", 40, 0),
             ("rays, along y", ["--propagator", "ray"], "y", 40, 1),
             ("asm, sun at 60 degrees", ["--propagator", "asm", "--sun-elevation", "60"], "x", 40, 1))
    for name, extra, axis, j, exact in cases:
        common = ["--size", str(n), "--depths", "0.05:1.5:10", *extra]
        ct("build", *common, "--threads", "2", "-o", t + "/full.npy")
        tab = np.load(t + "/full.npy").astype(np.float64)
        line = (lambda k: tab[:, k % n, :]) if axis == "x" else (lambda k: tab[:, :, k % n])
        got = {}
        for threads, at in (("1", j), ("2", j), ("2", j + 0.25)):  # 40/128 m and 40.25/128 m: exact in binary
            r = ct("slice", *common, "--threads", threads, "--" + ("y" if axis == "x" else "x"), repr(at / n),
                   "-o", t + "/l.npy")
            got[threads, at] = np.load(t + "/l.npy").astype(np.float64) if r.returncode == 0 else None
        if any(v is None for v in got.values()):
            check(False, "slice (%s) runs" % name)
            continue
        want_on = line(j)
        want_off = (0.75 * line(j) + 0.25 * line(j + 1)).astype(np.float32).astype(np.float64)
        scale = want_on.max(axis=1, keepdims=True)
        e_on, e_off = (float((np.abs(got[k] - w) / scale).max()) for k, w in ((("2", j), want_on), (("2", j + 0.25), want_off)))
        same = np.array_equal(got["1", j], got["2", j])
        if exact:
            check(same and e_on == 0 and e_off == 0, "slice (%s): the table's line bit for bit, on and off the grid, "
                  "1 and 2 threads" % name, (e_on, e_off, same))
        else:
            print("# %s: slice vs table row, max |difference| / the depth's peak: %.2g on the grid, %.2g off it"
                  % (name, e_on, e_off))
            check(same and e_on <= 1e-6 and e_off <= 1e-6, "slice (%s): the table's row to float rounding, on and "
                  "off the grid, 1 and 2 threads the same" % name, (e_on, e_off, same))

if __name__ == "__main__":
    sys.exit(main())
