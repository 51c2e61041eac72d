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
- the sky: a table with it is (1 - f) I + f of the table without, f(z)
  computed here from the published constants (f0 given, the diffuse
  attenuations (a + bb) / cos(theta_w) and (a + bb) / mu_d, a and bb from
  Pope and Fry's 0.0565 /m and Morel's 0.0019 /m at 550 nm, mu_d
  integrated here); under --preset sea with the sun 60 degrees high (a
  clear sky, coastal water) red flickers more than green, green more than
  blue at every depth 1 .. 10 m; an overcast sky leaves a uniform table.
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
