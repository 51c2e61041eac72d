"""The water's scattering in whole builds (the filter itself is checked
against photons in test_scattering.c):

- every depth keeps the mean 1 and nothing goes below 0;
- scattering only fades a pattern: the coefficient of variation (std /
  mean) with coastal water is below clear water's at every depth, turbid
  below coastal, and the fade deepens with depth (the ratio falls);
- --water none is the table without water, and every propagator takes
  the water (rays and waves too);
- a vertical slice with water is the table's line (the slice reads whole
  slices where the stage is not compact);
- colour: each channel's scattering at its own wavelength, b (550 /
  lambda): blue fades more than red under turbid water at 3 m, where the
  refraction's own colour difference is small next to it;
- the sidecar and the .vdb record the water and the sky;
- caustab focus's CV, shares above 1.5 and 2 x the mean and S^2 are
  NumPy's, and through --aperture those of NumPy's disk average; for an
  animation the time statistics at each sample (pooled), the shares above
  1.5 and 2 x the sample's own time mean and the flashes per second
  (upward crossings of 1.5 x it around the loop) are NumPy's too; a table
  of channels gives one of each a channel, each that channel's; a build's
  --stats FILE.json (the slices' statistics as they are made, no table
  kept) says what caustab focus --json says of the table written beside
  it, with and without --aperture, mono and colour, still and animated
  (the time statistics and flashes too: the build's first pass takes each
  sample's time mean);
- a table with coastal water is the table without it filtered by M =
  exp(lambda (K - 1)), K the transform of the one-event displacement law's
  pixel masses, all made here: Fournier-Forand typed here, its slope
  solved here for B = 0.0183, the mixture over the path G(rho) =
  int_0^1 F(rho / v) dv, each pixel's mass from rings whose arcs are cut
  exactly at the pixels' edges, the law wrapped around the tile: within
  1e-4 of the mean in rms and 3e-4 at the worst sample (a caustic's peak
  is 10-20 x the mean), at 0.5, 1 and 2 m (the law 0.8 to 3 tiles wide);
- shallow, overhead, no scattering: CV = that of the first-order field
  1 - (n-1)/n ((z + h) lap h + |grad h|^2) (the pixel's box applied)
  within 2% where z (n-1)/n rms(lap h) <= 0.1 (beam 4 x 4; the default's
  deficit printed);
- the sky: a table with it is (1 - f) I + f of the table without, f(z)
  computed here from the published constants (f0 given, the diffuse
  attenuations (a + bb) / cos(theta_w) and (a + bb) / mu_d, a and bb from
  Pope and Fry's 0.0565 /m and Morel's 0.0019 /m at 550 nm, mu_d
  integrated here); under --preset sea with the sun 60 degrees high (a
  clear sky, coastal water) red flickers more than green, green more than
  blue at every depth 1 .. 10 m; an overcast sky leaves a uniform table;
  with --irradiance the mean falls with depth as the sun's and the sky's
  light do (the level computed here);
Prints PASS/FAIL lines.
"""
import json, os, subprocess, tempfile
import numpy as np

from pycheck import CT, check, needs, status

BASE = ["--size", "128", "--tile", "0.5", "--depths", "0.25,0.5,1,2,4", "--threads", "2"]


def build(t, name, *args):
    out = os.path.join(t, name)
    r = subprocess.run([CT, "build", "--quiet", *BASE, *args, "-o", out], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    return np.load(out), json.load(open(out[:-4] + ".json"))


def cv(a):
    return a.std(axis=(1, 2)) / a.mean(axis=(1, 2))


def mean_cosine(n):
    """mu_d of a uniform sky refracted into water: E_d / E_0 (radiance n^2 T L
    in the solid angle shrunk by n^2 cos t / cos t_w)."""
    t = (np.arange(20000) + 0.5) * (np.pi / 2) / 20000
    c, st = np.cos(t), np.sin(t) / n
    ct = np.sqrt(1 - st ** 2)
    rs, rp = (c - n * ct) / (c + n * ct), (n * c - ct) / (n * c + ct)
    w = (1 - (rs ** 2 + rp ** 2) / 2) * c * np.sin(t)
    return w.sum() / (w / ct).sum()


def sky_checks(t):
    # overhead, clear water (B 0.0183), the sky's share 0.3 just below
    depths = np.array([0.25, 0.5, 1, 2, 4])
    clear_b, clear_excess = 0.037, 0.114 - 0.0565
    without, _ = build(t, "nosky.npy", "--water", "clear", "--sky", "none")
    with_sky, side = build(t, "sky.npy", "--water", "clear", "--sky", "0.3")
    k = (0.0565 + clear_excess) + (0.0183 * clear_b + 0.5 * 0.0019)
    sun, sky = 0.7 * np.exp(-k * depths), 0.3 * np.exp(-k / mean_cosine(1.333) * depths)
    f = sky / (sky + sun)
    expect = (1 - f)[:, None, None] * without + f[:, None, None]
    worst = float(np.abs(with_sky - expect).max())
    check(worst < 2e-5, "--sky 0.3: the table is (1 - f) I + f of the one without, f(z) computed here", worst)
    print("# --sky 0.3 in clear water: f at 0.25 .. 4 m %s" % " ".join("%.4f" % v for v in f))
    check(side.get("sky") == "fraction" and side.get("sky_fraction") == 0.3, "the sidecar records the sky",
          {k2: side.get(k2) for k2 in ("sky", "sky_fraction")})
    absolute, _ = build(t, "abs.npy", "--water", "clear", "--sky", "0.3", "--irradiance", "1000")
    plain_abs, _ = build(t, "abs0.npy", "--irradiance", "1000")
    n = 1.333
    t_flat = 1 - ((1 - n) / (1 + n)) ** 2  # overhead: both polarizations alike
    level = 1000 * t_flat * (np.exp(-k * depths) + 0.3 / 0.7 * np.exp(-k / mean_cosine(n) * depths))
    ratio = absolute.mean(axis=(1, 2)) / level
    check(np.abs(ratio - 1).max() < 1e-5 and np.abs(plain_abs.mean(axis=(1, 2)) / (1000 * t_flat) - 1).max() < 1e-5,
          "--irradiance with water and a sky: the mean at z is E T (e^(-K_sun z) + f0/(1-f0) e^(-K_sky z)), "
          "computed here; without them E T at every depth", ratio)
    over, _ = build(t, "over.npy", "--sky", "overcast")
    check(float(np.abs(over - 1).max()) < 1e-6, "--sky overcast (over clear water, no --water): a uniform table")

    out = os.path.join(t, "rgbsea.npy")
    r = subprocess.run([CT, "build", "--quiet", "--preset", "sea", "--size", "512", "--channels", "rgb",
                        "--sun-elevation", "60", "--depths", "1,2,3,4,6,8,10", "-o", out], capture_output=True,
                       text=True)
    a = np.load(out) if r.returncode == 0 else None
    if a is None:
        check(False, "--preset sea in colour builds", r.stderr)
        return
    cvs = [a[..., c].std(axis=(1, 2)) / a[..., c].mean(axis=(1, 2)) for c in range(3)]
    print("# --preset sea, N 512, sun 60: CV at 1 2 3 4 6 8 10 m: " + "; ".join(
        "%s %s" % (n, " ".join("%.3f" % v for v in c)) for n, c in zip("RGB", cvs)))
    check(np.all(cvs[0] > cvs[1]) and np.all(cvs[1] > cvs[2]),
          "--preset sea (coastal water, a clear sky), sun 60: red flickers more than green, green than blue, 1 .. 10 m",
          cvs)


def shallow_check(t):
    """Far above the first focus, overhead, small slopes: a ray from x meets
    depth z at X = x + (z + h) c grad h, c = (n-1)/n (the surface stands h
    above the depth's origin; crests focus), so I ~ 1 - c ((z + h) lap h +
    |grad h|^2), and its z term alone gives CV ~ z c rms(lap h); made here
    from the heights, filtered by the pixel's box (a beam's sample is its
    pixel's mean; the sun a point here). The beam refined 4 x 4 (its cells'
    straight edges at the pixel's scale, where lap h of this ocean lives,
    are the default's error: printed)."""
    heights = os.path.join(t, "h.npy")
    depths = [0.01, 0.02, 0.03, 0.05]
    tables = {}
    for rays in ("4", "1"):
        out = os.path.join(t, "shallow%s.npy" % rays)
        r = subprocess.run([CT, "build", "--quiet", "--size", "256", "--sun", "0", "--rays", rays, "--depths",
                            ",".join(map(str, depths)), "--surface-out", heights, "-o", out],
                           capture_output=True, text=True)
        if r.returncode != 0:
            check(False, "the shallow table builds", r.stderr)
            return
        tables[rays] = np.load(out).astype(float)
    h = np.load(heights)
    n, dx = h.shape[0], 1.0 / h.shape[0]
    k = 2 * np.pi * np.fft.fftfreq(n, d=dx)
    kx, ky = np.meshgrid(k, k)
    box = np.sinc(kx * dx / 2 / np.pi) * np.sinc(ky * dx / 2 / np.pi)
    hk = np.fft.fft2(h)
    real = lambda f: np.fft.ifft2(f).real
    gx, gy, lap = real(1j * kx * hk), real(1j * ky * hk), real(-(kx ** 2 + ky ** 2) * hk)
    c = (1.333 - 1) / 1.333
    worst, rows = 0.0, []
    for d, z in enumerate(depths):
        first = 1 - c * real(box * np.fft.fft2((z + h) * lap + gx ** 2 + gy ** 2))
        s = z * c * real(box * np.fft.fft2(lap)).std()
        want = first.std() / first.mean()
        got, default = (tables[r][d].std() / tables[r][d].mean() for r in ("4", "1"))
        rows.append("z %g: %.4f vs %.4f (z c rms lap %.4f; the default beam %.4f)" % (z, got, want, s, default))
        if s <= 0.1:
            worst = max(worst, abs(got / want - 1))
    print("# shallow CV, beam 4 x 4 against the first order: " + "; ".join(rows))
    check(worst <= 0.02, "shallow, overhead: CV = that of 1 - c ((z + h) lap h + |grad h|^2) within 2% where "
          "z c rms(lap h) <= 0.1 (beam 4 x 4)", worst)


def time_stats(a, seconds):
    """The time statistics of an animation's depth, a[frame][y][x]: the
    scintillation of each sample's series averaged over the samples, the
    shares above 1.5 and 2 x each sample's time mean, and the upward
    crossings of 1.5 x it a sample makes per second, around the loop."""
    m = a.mean(axis=0)
    si = (a.var(axis=0) / m ** 2).mean()
    over = a > 1.5 * m
    ups = (~np.roll(over, 1, axis=0) & over).sum()
    return [si, np.sqrt(si), over.mean(), (a > 2 * m).mean(), ups / (m.size * seconds)]


def table_and_focus(t, name, *args):
    """A 64^2 table on a 0.5 m tile, and what caustab focus --json says of it."""
    out = os.path.join(t, name)
    subprocess.run([CT, "build", "--quiet", "--size", "64", "--tile", "0.5", *args, "-o", out], check=True)
    got = json.loads(subprocess.run([CT, "focus", out, "--json"], capture_output=True, text=True).stdout)
    return np.load(out).astype(float), got


def focus_time_checks(t):
    a, got = table_and_focus(t, "anim.npy", "--depths", "0.25,0.5,1", "--loop", "2", "--frames", "12")
    worst = 0.0
    for d, row in enumerate(got["rows"]):
        want = time_stats(a[:, d], 2.0)
        have = [row[k] for k in ("time_scintillation", "time_cv", "time_above_1_5", "time_above_2", "flashes_per_s")]
        worst = max(worst, max(abs(h - w) / max(abs(w), 1e-3) for h, w in zip(have, want)))
    print("# focus, a 12-frame 2 s loop: flashes per second %s" % " ".join(
        "%.3f" % r["flashes_per_s"] for r in got["rows"]))
    check(worst < 1e-6 and got["cyclic"] and abs(got["frame_interval_s"] - 2 / 12) < 1e-12,
          "focus: an animation's time statistics and flashes per second are NumPy's (around the loop)", worst)
    a, got = table_and_focus(t, "chan.npy", "--depths", "0.25,1", "--water", "coastal", "--channels", "443,532,670")
    worst = 0.0
    for d, row in enumerate(got["rows"]):
        for c in range(3):
            v = a[d, ..., c]
            worst = max(worst, abs(row["cv"][c] - v.std() / v.mean()), abs(row["above_2"][c] - (v > 2 * v.mean()).mean()))
    check(got["channels"] == 3 and worst < 1e-6, "focus: a table of channels gives a CV and shares a channel, "
          "each that channel's (NumPy)", worst)


def ff_density(mu, psi, n=1.10):
    """Fournier-Forand's beta(psi) [1/sr] (Mobley, Sundman and Boss 2002)."""
    nu = (3 - mu) / 2
    d, d180 = 4 / (3 * (n - 1) ** 2) * np.sin(psi / 2) ** 2, 4 / (3 * (n - 1) ** 2)
    dn, d180n = d ** nu, d180 ** nu
    main = (nu * (1 - d) - (1 - dn) + (d * (1 - dn) - nu * (1 - d)) / np.sin(psi / 2) ** 2) / (
        4 * np.pi * (1 - d) ** 2 * dn)
    return main + (1 - d180n) / (16 * np.pi * (d180 - 1) * d180n) * (3 * np.cos(psi) ** 2 - 1)


def mixture_cdf(backscatter):
    """G(rho): the law of rho = v theta, v uniform on (0, 1) (where on the
    path the event was), theta the forward-scattered angle, FF's slope
    solved for the backscatter fraction by bisection on its integral."""
    lt = np.linspace(np.log(1e-15), np.log(np.pi / 2), 300001)
    th = np.exp(lt)

    def cdf(mu):
        f = ff_density(mu, th) * 2 * np.pi * np.sin(th) * th
        return np.concatenate([[0], np.cumsum((f[1:] + f[:-1]) / 2 * np.diff(lt))])
    lo, hi = 3.2, 4.0
    for _ in range(50):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if 1 - cdf(mid)[-1] < backscatter else (lo, mid)
    c = cdf((lo + hi) / 2)
    forward = c / c[-1]
    v = (np.arange(20000) + 0.5) / 20000

    def G(rho):
        return np.array([np.interp(np.log(np.maximum(np.minimum(r / v, np.pi / 2), 1e-15)), lt, forward).mean()
                         for r in np.atleast_1d(rho)])
    return G


def circle_in_pixels(r):
    """The pixels a circle of radius r [pixels] about a pixel's centre
    passes through and the share of its length in each: the arcs between
    its crossings of the pixels' edges (x or y = k + 1/2)."""
    ks = np.arange(-np.floor(r + 0.5) - 1, np.floor(r + 0.5) + 2) + 0.5
    ks = ks[np.abs(ks) < r]
    ang = np.sort(np.mod(np.concatenate([np.arccos(ks / r), -np.arccos(ks / r), np.arcsin(ks / r),
                                         np.pi - np.arcsin(ks / r), [0.0]]), 2 * np.pi))
    ang = np.concatenate([ang, [ang[0] + 2 * np.pi]])
    mid = (ang[1:] + ang[:-1]) / 2
    return (np.floor(r * np.cos(mid) + 0.5).astype(int), np.floor(r * np.sin(mid) + 0.5).astype(int),
            np.diff(ang) / (2 * np.pi))


def pixel_masses(G, n, pixel, z):
    """The displacement law's mass in each pixel of the periodic n x n grid
    (overhead: radial, r = rho z): rings, finer near the centre."""
    out = np.zeros((n, n))
    reach = np.pi / 2 * z / pixel
    out[0, 0] = G(0.5 * pixel / z)[0]
    near = 0.5 * 1.01 ** np.arange(0, 139)  # to 2 pixels, 1% wide
    edges = np.unique(np.concatenate([near[near < reach], np.arange(near[-1], reach, 0.02), [reach]]))
    g = G(edges * pixel / z)
    for k in range(len(edges) - 1):
        if g[k + 1] > g[k]:
            x, y, share = circle_in_pixels((edges[k] + edges[k + 1]) / 2)
            np.add.at(out, (y % n, x % n), (g[k + 1] - g[k]) * share)
    return out


def independent_water_check(t):
    n, tile, b, backscatter = 128, 1.0, 0.219, 0.0183
    G = mixture_cdf(backscatter)
    worst_max, worst_rms = 0.0, 0.0
    for z in (0.5, 1.0, 2.0):
        common = ["--quiet", "--size", str(n), "--tile", str(tile), "--depths", str(z), "--sun", "0", "--sky", "none"]
        subprocess.run([CT, "build", *common, "-o", os.path.join(t, "dry.npy")], check=True)
        subprocess.run([CT, "build", *common, "--water", "coastal", "-o", os.path.join(t, "wet.npy")], check=True)
        dry = np.load(os.path.join(t, "dry.npy"))[0].astype(float)
        wet = np.load(os.path.join(t, "wet.npy"))[0].astype(float)
        K = np.fft.fft2(pixel_masses(G, n, tile / n, z)).real
        want = np.fft.ifft2(np.fft.fft2(dry) * np.exp(b * (1 - backscatter) * z * (K - 1))).real
        err = (wet - want) / dry.mean()
        print("# coastal water at %g m, overhead: the library's against M made here: worst %.2g, rms %.2g of the mean "
              "(the water's own effect: worst %.2f)" % (z, np.abs(err).max(), np.sqrt((err ** 2).mean()),
                                                        np.abs(wet - dry).max() / dry.mean()))
        worst_max, worst_rms = max(worst_max, np.abs(err).max()), max(worst_rms, np.sqrt((err ** 2).mean()))
    check(worst_rms < 1e-4 and worst_max < 3e-4, "a table with water = the table without it filtered by M made "
          "independently here (1e-4 of the mean rms, 3e-4 worst; 0.5 .. 2 m)", (worst_max, worst_rms))


def stats_checks(t):
    worst, same, keys = 0.0, True, 0
    cases = (("still", "--depths", "0.25,0.5,1"), ("colour", "--depths", "0.25,1", "--channels", "rgb"),
             ("animation", "--depths", "0.25,1", "--loop", "2", "--frames", "6"))
    for aperture in ([], ["--aperture", "0.02"]):
        for name, *args in cases:
            table, stats = os.path.join(t, "st_%s.npy" % name), os.path.join(t, "st_%s_stats.json" % name)
            subprocess.run([CT, "build", "--quiet", "--size", "64", "--tile", "0.5", *args, *aperture, "-o", table,
                            "--stats", stats], check=True)
            got = json.load(open(stats))
            want = json.loads(subprocess.run([CT, "focus", table, "--json", *aperture], capture_output=True,
                                             text=True).stdout)
            for rg, rw in zip(got["rows"], want["rows"]):
                same = same and set(rg) == set(rw)
                for k, v in rw.items():
                    for a, b in zip(np.atleast_1d(rg.get(k)), np.atleast_1d(v)):
                        worst, keys = max(worst, abs(a - b) / max(abs(b), 1e-12)), keys + 1
            same = same and got["frames"] == want["frames"] and got["channels"] == want["channels"] and \
                got.get("cyclic") == want.get("cyclic") and got["aperture_m"] == want["aperture_m"]
    check(worst < 1e-8 and same and keys > 100, "build --stats FILE.json = caustab focus --json of the table "
          "(still, colour, animation with its time statistics and flashes; with and without --aperture)",
          (worst, same, keys))


def focus_checks(t):
    """caustab focus: the statistics per depth against NumPy's of the same
    table, and through a collector against NumPy's disk average (pixels
    weighed by the part of them inside, 16 x 16 points here)."""
    out = os.path.join(t, "focus.npy")
    subprocess.run([CT, "build", "--quiet", "--size", "128", "--tile", "0.5", "--depths", "0.25,0.5,1", "-o", out],
                   check=True)
    a = np.load(out).astype(float)
    plain = json.loads(subprocess.run([CT, "focus", out, "--json"], capture_output=True, text=True).stdout)
    worst = 0.0
    for d, row in enumerate(plain["rows"]):
        v = a[d]
        want = [v.std() / v.mean(), (v > 1.5 * v.mean()).mean(), (v > 2 * v.mean()).mean(), v.var() / v.mean() ** 2]
        got = [row["cv"], row["above_1_5"], row["above_2"], row["scintillation"]]
        worst = max(worst, max(abs(g - w) for g, w in zip(got, want)))
    check(worst < 1e-6, "focus: CV, the shares above 1.5 and 2 x the mean and S^2 are NumPy's of the table", worst)
    n, dx, aperture = a.shape[1], 0.5 / a.shape[1], 0.02
    r = aperture / 2 / dx
    sub = (np.arange(16) + 0.5) / 16 - 0.5
    reach = int(np.ceil(r + 0.5))
    kernel = np.zeros((n, n))
    for j in range(-reach, reach + 1):
        for i in range(-reach, reach + 1):
            x, y = np.meshgrid(i + sub, j + sub)
            kernel[j % n, i % n] = ((x ** 2 + y ** 2) <= r * r).mean()
    kernel /= kernel.sum()
    got = json.loads(subprocess.run([CT, "focus", out, "--json", "--aperture", str(aperture)], capture_output=True,
                                    text=True).stdout)
    worst = 0.0
    for d, row in enumerate(got["rows"]):
        v = np.fft.ifft2(np.fft.fft2(a[d]) * np.fft.fft2(kernel)).real
        worst = max(worst, abs(row["cv"] / (v.std() / v.mean()) - 1))
    print("# focus --aperture 0.02 on dx %.4f m: CV %s (without: %s)" % (
        dx, " ".join("%.3f" % r_["cv"] for r_ in got["rows"]), " ".join("%.3f" % r_["cv"] for r_ in plain["rows"])))
    check(worst < 0.01 and got["aperture_m"] == aperture,
          "focus --aperture: the CV of the disk-averaged table, NumPy's within 1%", worst)
    focus_time_checks(t)
    stats_checks(t)
    small = subprocess.run([CT, "focus", out, "--aperture", "0.001"], capture_output=True, text=True)
    check(small.returncode == 2 and "smaller than a pixel" in small.stderr, "an aperture below a pixel is refused",
          small.stderr)


def main():
    with tempfile.TemporaryDirectory() as t:
        tables = {w: build(t, w + ".npy", "--water", w)[0] for w in ("none", "clear", "coastal", "turbid")}
        worst = max(float(np.abs(a.mean(axis=(1, 2)) - 1).max()) for a in tables.values())
        low = min(float(a.min()) for a in tables.values())
        check(worst < 2e-5 and low >= 0, "with water every depth keeps the mean 1, nothing below 0",
              (worst, low))
        c = {w: cv(a) for w, a in tables.items()}
        print("# CV by depth 0.25 .. 4 m: " + "; ".join(
            "%s %s" % (w, " ".join("%.3f" % v for v in c[w])) for w in c))
        check(np.all(c["clear"] < c["none"]) and np.all(c["coastal"] < c["clear"]) and
              np.all(c["turbid"] < c["coastal"]), "CV: none > clear > coastal > turbid at every depth", c)
        ratio = c["coastal"] / c["none"]
        check(np.all(np.diff(ratio) < 0), "coastal water's fade deepens with depth (CV ratio to clear water falls)",
              ratio)
        plain, _ = build(t, "plain.npy")
        check(np.array_equal(plain, tables["none"]), "--water none is the table without --water")
        for prop in ("ray", "asm"):
            a, _ = build(t, prop + ".npy", "--propagator", prop, "--water", "coastal")
            b, _ = build(t, prop + "0.npy", "--propagator", prop)
            check(abs(float(a.mean()) - float(b.mean())) < 1e-4 and np.all(cv(a)[1:] < cv(b)[1:]),
                  "--propagator %s takes the water: the same mean, a lower CV" % prop, (cv(a), cv(b)))

        out = os.path.join(t, "line.npy")
        r = subprocess.run([CT, "slice", "--quiet", *BASE, "--water", "coastal", "--y", "0.125", "-o", out],
                           capture_output=True, text=True)
        line = np.load(out) if r.returncode == 0 else None
        check(line is not None and np.abs(line - tables["coastal"][:, 32, :]).max() < 1e-5,
              "caustab slice with water = the table's line (y = 0.125 m, row 32)",
              r.stderr if line is None else float(np.abs(line - tables["coastal"][:, 32, :]).max()))

        rgb, side = build(t, "rgb.npy", "--channels", "rgb", "--water", "turbid")
        mono = {}
        for ch in side["channels"]:
            m, _ = build(t, ch["name"] + ".npy", "--ior", repr(ch["ior"]))
            mono[ch["name"]] = cv(m)[3]
        got = [cv(rgb[..., k])[3] for k in range(3)]
        print("# turbid, 2 m: CV R G B %s; without water %s" % (
            " ".join("%.3f" % g for g in got), " ".join("%.3f" % mono[n] for n in ("R", "G", "B"))))
        spread = max(mono.values()) / min(mono.values())
        check(got[0] > got[1] > got[2] and spread < 1.02,
              "turbid water at 2 m: red flickers more than green, green more than blue (without water the "
              "channels' CVs within 2%)", (got, mono))
        check(side["water"] == {"scattering": 1.824, "absorption": 0.366 - 0.0565, "backscatter": 0.0183},
              "the sidecar records the water at 550 nm", side.get("water"))
        sky_checks(t)
        independent_water_check(t)
        shallow_check(t)
        focus_checks(t)
        if needs("the water in a .vdb's metadata", "pyopenvdb"):
            import pyopenvdb as vdb
            path = os.path.join(t, "w.vdb")
            subprocess.run([CT, "build", "--quiet", *BASE, "--depths", "0.5:2:4", "--water", "coastal", "-o", path],
                           check=True)
            meta = vdb.readAllGridMetadata(path)[0]
            check(abs(meta["water_scattering"] - 0.219) < 1e-12 and abs(meta["water_backscatter"] - 0.0183) < 1e-12,
                  "the .vdb records water_scattering and water_backscatter (pyopenvdb)", str(meta))
    return status()


if __name__ == "__main__":
    raise SystemExit(main())
