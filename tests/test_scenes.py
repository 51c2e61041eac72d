"""The POV-Ray scenes, checked by properties of their renders (POV-Ray
itself, thumbnails; OpenImageIO reads the EXR and PNG images):

- make render's path (scripts/render.sh) renders both scenes, and caustab
  tonemap leaves under 1% of each image at full white;
- the pool floor is the table: seen from straight above (Probe=1), every
  texel equals the table's slice at that depth (the .npy, independently
  written) to the precision of POV-Ray's half-float EXR;
- the visible water is the exported surface: POV-Ray's trace() down onto
  NAME_Water hits the height of the .npy heights at random samples, for
  the .npy and the .exr flavours of --surface-out;
- Snell's window: looking straight up through a flat surface, the sky
  ends at the critical angle asin(1 / n) (48.6 degrees);
- the shafts follow the sun: seen from the side, their tilt from vertical
  is the refracted angle asin(cos(elevation) / n), 0 under an overhead sun,
  28.8 degrees under a sun 50 degrees high;
- no band: no row of the underwater image jumps from its neighbours;
- the loop: clock 0 and clock 1 render the same, clock 0.25 differs; the
  default pool (--preset pool) changes slowly enough that floor slices
  1/24 s apart correlate >= 0.7 (measured and printed);
- another seed gives another image.
Prints PASS/FAIL lines.
"""
import math, os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, ROOT, check, needs, status

SCENES = os.path.join(ROOT, "scenes")


def read(path, channels=3):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    px = np.asarray(inp.read_image(0, 0, 0, channels, oiio.FLOAT)).reshape(spec.height, spec.width, channels)
    inp.close()
    return px


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def render_sh(out, scenes="pool underwater", **env):
    e = dict(os.environ, OUT=out, WIDTH="128", HEIGHT="72", SIZE="256", SCENES=scenes, **env)
    return run(["bash", os.path.join(ROOT, "scripts", "render.sh")], cwd=ROOT, env=e)


def povray(scene, tables, out, w, h, *extra):
    return run(["povray", "-D", "+I" + os.path.join(SCENES, scene + ".pov"), "+O" + out, "+FE", "+W%d" % w,
                "+H%d" % h, "-A", "-GA", "+L" + tables, "+L" + SCENES] + list(extra))


def build(*args):
    loop = [] if "--surface" in args else ["--loop", "4"]  # the ocean moves; other surfaces are still
    return run([CT, "build", "--quiet", "--preset", "pool", "--size", "256", *loop] + list(args))


def luminance(px):
    return px[..., :3] @ np.array([0.2126, 0.7152, 0.0722])


def full_white_share(png):
    px = read(png)
    return float(np.mean(np.all(px >= 1.0, axis=2)))


def check_render_path(t):
    r = render_sh(t + "/a")
    ok = r.returncode == 0 and all(read(t + "/a/%s.png" % s).max() > 0.05 for s in ("pool", "underwater"))
    check(ok, "render.sh: pool.pov and underwater.pov render and tone map", r.stdout + r.stderr)
    if ok:
        shares = {s: full_white_share(t + "/a/%s.png" % s) for s in ("pool", "underwater")}
        print("# share of pixels at full white: " + ", ".join("%s %.2f%%" % (s, 100 * v) for s, v in shares.items()))
        check(max(shares.values()) < 0.01, "tone mapping: under 1% of each scene image at full white", shares)
        rows = luminance(read(t + "/a/underwater.png")).mean(axis=1)
        jumps = np.abs(np.diff(rows))
        print("# underwater rows: largest jump between neighbours %.4f, median %.4f" % (jumps.max(), np.median(jumps)))
        check(jumps.max() < 0.04 and jumps.max() < 8 * np.median(jumps) + 0.01,
              "underwater: no row is a band (no jump between neighbouring rows)", jumps.max())
    r3 = render_sh(t + "/s2", "pool", SEED="2")
    d = np.abs(read(t + "/s2/pool.png") - read(t + "/a/pool.png")).mean() if ok and r3.returncode == 0 else 0
    check(d > 0.01, "another seed, another image", "mean |difference| %.4f %s" % (d, r3.stderr))


def check_floor_is_table(t):
    tab = t + "/floor"
    os.makedirs(tab)
    r = build("--depth", "1.4", "-o", tab + "/pool_floor.exr", "-o", tab + "/pool_floor.npy",
              "--surface-out", tab + "/pool_surface.exr")
    p = povray("pool", tab, t + "/probe.exr", 256, 256, "Declare=Probe=1")
    if r.returncode or p.returncode:
        return check(False, "pool floor: probe renders", r.stderr + p.stderr[-300:])
    img, table = read(t + "/probe.exr")[:, :, 0], np.load(tab + "/pool_floor.npy")[0]
    err = np.abs(img - table).max() / table.max()
    print("# pool floor seen from above vs the table's slice: max |difference| %.2e of the peak %.2f" % (err, table.max()))
    check(err < 1e-3, "pool floor: every texel is the table's slice at the floor's depth (half-float precision)", err)


TRACE_POV = """#version 3.7;
#include "%(stem)s.inc"
#declare W = %(p)s_Water(0, 0, 2 * %(p)s_Tile, 2 * %(p)s_Tile, -1);
#fopen O "%(out)s" write
#declare R = seed(7);
#for (K, 0, 299)
  #declare I = floor(rand(R) * (2 * %(p)s_N - 2)) + 1; #declare J = floor(rand(R) * (2 * %(p)s_N - 2)) + 1;
  #declare Nrm = <0, 0, 0>;
  #declare P = trace(W, <I * %(p)s_Tile / %(p)s_N, 1, J * %(p)s_Tile / %(p)s_N>, -y, Nrm);
  #write (O, I, " ", J, " ", str(P.y, 0, 12), "\\n")
#end
#fclose O
camera { location <0, 3, -3> look_at 0 }
"""


def check_surface_is_exported(t):
    worst = []
    for ext in ("npy", "exr"):
        d = t + "/surf_" + ext
        os.makedirs(d)
        stem = "water"
        r = build("--depth", "1", "-o", d + "/f.npy", "--surface-out", "%s/%s.%s" % (d, stem, ext))
        h = None
        if r.returncode == 0:
            h = np.load(d + "/water.npy") if ext == "npy" else read(d + "/water.exr", 1)[:, :, 0].astype(float)
        with open(d + "/trace.pov", "w") as f:
            f.write(TRACE_POV % {"stem": stem, "p": stem, "out": d + "/trace.txt"})
        p = run(["povray", "-D", "+I" + d + "/trace.pov", "+O" + d + "/t.png", "+W8", "+H8", "-GA", "+L" + d])
        if h is None or p.returncode or not os.path.exists(d + "/trace.txt"):
            check(False, "surface .%s: the include traces" % ext, r.stderr + p.stderr[-300:])
            continue
        data = np.loadtxt(d + "/trace.txt")
        n = h.shape[0]
        i, j = data[:, 0].astype(int) % n, data[:, 1].astype(int) % n
        err = np.abs(data[:, 2] - h[j, i]).max()
        worst.append(err)
        print("# --surface-out .%s: POV-Ray's surface vs the exported heights (rms %.2f mm, range %.2f mm): "
              "max |difference| %.2e m over 300 samples, 2 x 2 tiles" % (ext, 1e3 * h.std(), 1e3 * np.ptp(h), err))
        check(err < 1e-3 * np.ptp(h), "surface .%s: the water POV-Ray renders is the exported height field "
              "(x = table x, z = table y), to 1e-3 of its range" % ext, err)


def check_snell_window(t):
    tab = t + "/snell"
    os.makedirs(tab)
    flat = ["--surface", "sine", "--amplitude", "0", "--sun-elevation", "70"]
    r1 = build(*flat, "--depth", "2", "-o", tab + "/uw_floor.exr", "--surface-out", tab + "/uw_surface.exr")
    r2 = build(*flat, "--depths", "0:2:8", "--out-size", "32", "-o", tab + "/uw_volume.df3")
    n = 321
    p = povray("underwater", tab, t + "/up.exr", n, n, "Declare=Probe=1", "Declare=Camera_Y=-1")
    if r1.returncode or r2.returncode or p.returncode:
        return check(False, "Snell's window: the upward view renders", r1.stderr + r2.stderr + p.stderr[-300:])
    lum = luminance(read(t + "/up.exr"))
    f = (n / 2) / math.tan(math.radians(150 / 2))  # pixels: the camera's focal length for 150 degrees across
    yy, xx = np.mgrid[0:n, 0:n] - (n - 1) / 2
    zenith = np.degrees(np.arctan(np.hypot(xx, yy) / f))
    # the radial profile, the median of each 0.5 degree ring (robust to the sun's disk)
    rings = np.arange(0, 70, 0.5)
    prof = np.array([np.median(lum[(zenith >= a) & (zenith < a + 0.5)]) if np.any((zenith >= a) & (zenith < a + 0.5))
                     else np.nan for a in rings])
    rings, prof = rings[np.isfinite(prof)], prof[np.isfinite(prof)]
    inside, outside = np.median(prof[rings < 30]), np.median(prof[(rings > 55) & (rings < 70)])
    k = int(np.argmax(np.abs(np.diff(prof))))  # the sharpest change: from the sky to the mirror of the water
    edges = [(rings[k] + rings[k + 1]) / 2 + 0.25]
    crit = math.degrees(math.asin(1 / 1.333))
    print("# Snell's window (flat water, looking up): the sky ends %.2f degrees from the zenith (window %.3f, "
          "outside %.3f); the critical angle is %.2f" % (edges[0], inside, outside, crit))
    check(max(abs(e - crit) for e in edges) < 3, "Snell's window: its edge is at the critical angle (within 3 degrees)",
          edges)


def shaft_tilt(img):
    """The tilt of the streaks from vertical [degrees]: the shear that makes
    the image's columns most alike along their length (the streaks line up
    with the columns), i.e. the largest variance of the column sums."""
    img = img - img.mean()
    h, w = img.shape
    best = (-1, 0)
    for deg in np.arange(-40, 40.01, 0.5):
        s = math.tan(math.radians(deg))
        cols = np.zeros(w)
        for r in range(h):  # row r at height (h/2 - r) is shifted back by s * that height
            shift = s * (r - h / 2)
            x = np.arange(w) + shift
            cols += np.interp(x, np.arange(w), img[r], period=w)
        v = cols[w // 8: -w // 8].var()
        best = max(best, (v, deg))
    return best[1]


def check_shafts(t):
    tilts = {}
    for el in (90, 50):
        tab = t + "/shaft%d" % el
        os.makedirs(tab)
        sun = ["--sun-elevation", str(el), "--sun-azimuth", "0"]
        r1 = build(*sun, "--depth", "2", "-o", tab + "/uw_floor.exr", "--surface-out", tab + "/uw_surface.exr")
        r2 = build(*sun, "--depths", "0:2:32", "--out-size", "128", "-o", tab + "/uw_volume.df3")
        p = povray("underwater", tab, t + "/side%d.exr" % el, 160, 160, "Declare=Probe=2", "Declare=Camera_Y=-1")
        if r1.returncode or r2.returncode or p.returncode:
            return check(False, "shafts: the side view renders", r1.stderr + r2.stderr + p.stderr[-300:])
        tilts[el] = shaft_tilt(luminance(read(t + "/side%d.exr" % el)))
    want = {el: math.degrees(math.asin(math.cos(math.radians(el)) / 1.333)) for el in tilts}
    print("# shaft tilt from vertical: %s (refracted sun: %s)" %
          (", ".join("%.1f at elevation %d" % (abs(v), k) for k, v in tilts.items()),
           ", ".join("%.1f" % want[k] for k in tilts)))
    check(all(abs(abs(tilts[k]) - want[k]) < 3 for k in tilts),
          "shafts: tilted by the refracted sun's angle (0 and 28.8 degrees, within 3)", tilts)


def check_loop(t):
    tab = t + "/loop"
    os.makedirs(tab)
    r = build("--frames", "4", "--depth", "1.4", "-o", tab + "/pool_floor.exr", "--surface-out", tab + "/pool_surface.exr")
    imgs = {}
    for k in ("0", "1", "0.25"):
        p = povray("pool", tab, t + "/k%s.exr" % k, 96, 54, "+K" + k)
        imgs[k] = read(t + "/k%s.exr" % k) if p.returncode == 0 else None
    ok = r.returncode == 0 and all(v is not None for v in imgs.values())
    same = ok and np.array_equal(imgs["0"], imgs["1"])
    moved = ok and not np.array_equal(imgs["0"], imgs["0.25"])
    check(same and moved, "loop: clock 0 and clock 1 render the same (surface and floor), clock 0.25 differs",
          r.stderr[-300:])


def check_frame_correlation(t):
    """The default pool at 24 fps: consecutive floor slices at 1.4 m."""
    corr = []
    for k, t0 in enumerate((0.0, 1.0, 2.0)):
        a, b = t + "/c%da.npy" % k, t + "/c%db.npy" % k
        r1 = run([CT, "build", "--quiet", "--preset", "pool", "--loop", "4", "--depth", "1.4", "--time", str(t0), "-o", a])
        r2 = run([CT, "build", "--quiet", "--preset", "pool", "--loop", "4", "--depth", "1.4", "--time",
                  repr(t0 + 1 / 24), "-o", b])
        if r1.returncode or r2.returncode:
            return check(False, "frame correlation: builds", r1.stderr + r2.stderr)
        corr.append(np.corrcoef(np.load(a)[0].ravel(), np.load(b)[0].ravel())[0, 1])
    print("# default pool (--preset pool, 1024^2 on 4 m), floor at 1.4 m, frames 1/24 s apart: correlation %s" %
          ", ".join("%.3f" % c for c in corr))
    check(min(corr) >= 0.7, "frame correlation: consecutive 24 fps floor slices of the default pool correlate >= 0.7",
          corr)


def main():
    if not needs("scenes: POV-Ray renders of the tables", "povray", "OpenImageIO"):
        return status()
    t = tempfile.mkdtemp()
    check_render_path(t)
    check_floor_is_table(t)
    check_surface_is_exported(t)
    check_snell_window(t)
    check_shafts(t)
    check_loop(t)
    check_frame_correlation(t)
    return status()


if __name__ == "__main__":
    sys.exit(main())
