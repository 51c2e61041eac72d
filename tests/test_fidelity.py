"""Fidelity on rough height maps (tests/rough.py: periodic, band-limited to
Nyquist, three quarters of the curvature variance above a quarter of it).

- One meaning of a sample: a ray table's sample, like a beam's, is the
  mean irradiance over its pixel's square. Each ray is binned by the share
  of its footprint (a tent of half width 1/S of a pixel) in each pixel, so
  ray S x S converges to beam S x S as S grows: the error
  rms(blur(ray) - blur(beam)) / std(blur(beam)) (blur: a Gaussian of
  sigma 1 pixel) falls with S at every depth 0.15 .. 2.5 m, overhead and
  under a sun 50 degrees high at azimuth 30, and is within 0.02 at S = 16
  (a bilinear splat of points, a tent two pixels wide, stayed 0.03 - 0.04
  off at any S). The table is printed.
- The sunlight truth (tests/data/, made by tests/fidelity_truth.py apart
  from caustab: Snell-exact rays from the map's interpolant, each binned by
  its tent's shares, the pixel means; a point sun, or directions over the
  sun's disk), three maps (seeds 1, 2, 3: rms slope 0.023) and a steep one
  (seed 4, rms slope 0.18), overhead and at 50 / 30, depths 0.15 .. 2.5 m:
  - a point sun: beam 8 x 8 within 0.005 of it (the cells' geometry);
  - the sun's disk: the default build (the beam refined to
    --beam-tolerance, job/refine.c) within 0.03 of it at every depth; the
    plan's estimated error within a factor 2 of the measured one at every
    depth, for the default and for a given --rays 1; 2 x 2 nearer than
    1 x 1. The accuracy table (beam 1, 2, 4 and the default) is printed.
- The refined default is the same for 1 and 2 threads (bit for bit), and
  its sidecar records what the plan said it would choose.
- A flat map gives 1 in every pixel at S = 1 (the bilinear splat), 3
  and 4 (the rays' tents, 1/S apart, add up to 1 everywhere).
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

import rough
from pycheck import CT, check, status

DEPTHS = (0.15, 0.4, 0.8, 1.5, 2.5)
SUN50 = ["--sun-elevation", "50", "--sun-azimuth", "30"]
SUNS = (("overhead", []), ("sun 50 / 30", SUN50))
HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")


def table(t, name, *args, threads=None):
    path = os.path.join(t, name + ".npy")
    extra = ["--threads", str(threads)] if threads else []
    r = subprocess.run([CT, "build", "--quiet", "--precision", "double", "--depths", ",".join(map(str, DEPTHS)),
                        *extra, *args, "-o", path], capture_output=True, text=True)
    return np.load(path) if r.returncode == 0 else None


def plan(*args):
    r = subprocess.run([CT, "plan", "--json", "--precision", "double", "--depths", ",".join(map(str, DEPTHS)), *args,
                        "-o", "x.npy"], capture_output=True, text=True)
    return json.loads(r.stdout) if r.returncode == 0 else None


def row(values, digits=4):
    return " ".join("%.*f" % (digits, v) for v in values)


def test_rays_converge_to_beams(t, hm):
    for label, sun in SUNS:
        errors = {}
        for s in (2, 4, 8, 16):
            common = ["--heightmap", hm, "--tile", "1", "--rays", str(s), *sun]
            beam, ray = table(t, "beam", *common), table(t, "ray", "--propagator", "ray", *common)
            errors[s] = rough.error(ray, beam) if beam is not None and ray is not None else np.full(len(DEPTHS), np.inf)
            print("# %s, ray %2d x %-2d against beam %2d x %-2d at %s m: %s" % (
                label, s, s, s, s, " ".join(map(str, DEPTHS)), row(errors[s])))
        falling = all(np.all(errors[b] < errors[a]) for a, b in ((2, 4), (4, 8), (8, 16)))
        check(falling and np.all(errors[16] < 0.02),
              "fidelity: ray S x S converges to beam S x S on a rough map (%s): falls with S, within 0.02 at 16" % label,
              {s: np.round(e, 4).tolist() for s, e in errors.items()})


def test_point_sun(t, hm):
    """A point sun: beam 8 x 8 within 0.005 of the rays' truth (the geometry)."""
    for label, sun, name in (("overhead", [], "truth_rough1_point.npy"), ("sun 50 / 30", SUN50, "truth_rough1_point50.npy")):
        point = np.load(os.path.join(HERE, name)).astype(float)
        a = table(t, "beam", "--heightmap", hm, "--tile", "1", "--rays", "8", "--sun-radius", "0", *sun)
        e = rough.error(a, point) if a is not None else np.full(len(DEPTHS), np.inf)
        print("# rough map 1, %s, a point sun: beam 8 x 8 against the truth at %s m: %s" % (
            label, " ".join(map(str, DEPTHS)), row(e)))
        check(np.all(e < 0.005), "fidelity: on a rough map (%s, a point sun) beam 8 x 8 is within 0.005 of the "
              "Snell-exact rays' truth at 0.15 .. 2.5 m" % label, np.round(e, 4).tolist())


# (seed, sun, truth): 12 x 12 rays and 91 directions for seed 1, 8 x 8 and 37 for the others
# (tests/data/README: the two agree to 0.0006 - 0.0050)
TRUTHS = ((1, "overhead", [], "truth_rough1_overhead.npy"), (1, "sun 50 / 30", SUN50, "truth_rough1_sun50.npy"),
          (2, "overhead", [], "truth_rough2_overhead.npy"), (2, "sun 50 / 30", SUN50, "truth_rough2_sun50.npy"),
          (3, "overhead", [], "truth_rough3_overhead.npy"), ("steep 4", "overhead", [], "truth_steep4_overhead.npy"))


def within_factor(estimate, measured, factor=2.0):
    estimate, measured = np.asarray(estimate), np.asarray(measured)
    return bool(np.all(estimate <= factor * measured) and np.all(measured <= factor * estimate))


def test_against_truth(t, maps):
    """The sun's disk: the default within 0.03, the estimate within a factor 2."""
    for seed, label, sun, name in TRUTHS:
        hm, truth = maps[seed], np.load(os.path.join(HERE, name)).astype(float)
        common = ["--heightmap", hm, "--tile", "1", *sun]
        errors = {}
        for s in (1, 2, 4):
            a = table(t, "beam", *common, "--rays", str(s))
            errors[s] = rough.error(a, truth) if a is not None else np.full(len(DEPTHS), np.inf)
        a = table(t, "beam", *common)
        errors["default"] = rough.error(a, truth) if a is not None else np.full(len(DEPTHS), np.inf)
        chosen, given = plan(*common), plan(*common, "--rays", "1")
        ref = chosen["refinement"] if chosen else None
        for s in (1, 2, 4, "default"):
            what = "beam %d x %d" % (s, s) if s != "default" else "the default (%d x %d cells, the disk's %d x %d grid)" % (
                ref["rays"], ref["rays"], ref["disk_resolve"], ref["disk_resolve"]) if ref else "the default"
            print("# rough map %s, %s, the sun's disk: %s against the truth at %s m: %s" % (
                seed, label, what, " ".join(map(str, DEPTHS)), row(errors[s], 3)))
        check(np.all(errors["default"] < 0.03), "fidelity: rough map %s (%s, the sun's disk): the default build is "
              "within 0.03 of the truth at 0.15 .. 2.5 m" % (seed, label), np.round(errors["default"], 4).tolist())
        check(np.all(errors[2] < errors[1]), "fidelity: rough map %s (%s, the sun's disk): beam 2 x 2 is nearer the "
              "truth than beam 1 x 1 at every depth" % (seed, label), {s: np.round(v, 4).tolist() for s, v in errors.items()})
        for what, p, measured in (("the default", chosen, errors["default"]), ("--rays 1", given, errors[1])):
            estimate = p["refinement"]["estimated_error"] if p and p.get("refinement") else [np.nan] * len(DEPTHS)
            print("# rough map %s, %s: %s's estimated error at %s m: %s (measured %s)" % (
                seed, label, what, " ".join(map(str, DEPTHS)), row(estimate), row(measured)))
            check(within_factor(estimate, measured), "fidelity: rough map %s (%s): the plan's estimated error of %s is "
                  "within a factor 2 of the measured error at every depth" % (seed, label, what),
                  {"estimate": np.round(estimate, 4).tolist(), "measured": np.round(measured, 4).tolist()})


def test_refined_build(t, hm):
    """Bit for bit for any thread count; the sidecar says what the plan said."""
    common = ["--heightmap", hm, "--tile", "1", *SUN50]
    one, two = table(t, "one", *common, threads=1), table(t, "two", *common, threads=2)
    check(one is not None and two is not None and np.array_equal(one, two),
          "fidelity: the refined default is the same table on 1 and 2 threads (bit for bit)")
    side = json.load(open(os.path.join(t, "two.json")))
    p = plan(*common)
    ref, said = side.get("refinement"), p["refinement"] if p else None
    same = ref and said and all(ref[k] == said[k] for k in ("rays", "disk_resolve", "tolerance")) and \
        np.allclose(ref["estimated_error"], said["estimated_error"], rtol=0.01, atol=1e-4)
    check(bool(same), "fidelity: the sidecar records the refinement and the estimated error per depth the plan gave",
          {"sidecar": ref, "plan": said})


def test_flat_rays(t):
    flat = os.path.join(t, "flat.npy")
    np.save(flat, np.zeros((64, 64)))
    ok = True
    for s in (1, 3, 4):
        a = table(t, "flat_ray", "--heightmap", flat, "--propagator", "ray", "--rays", str(s), "--sun-elevation", "50")
        ok &= a is not None and float(np.max(np.abs(a - 1))) < 1e-12
    check(ok, "fidelity: rays on a flat map give 1 in every pixel (S = 1, 3, 4: the footprints add up to 1)")


def main():
    with tempfile.TemporaryDirectory() as t:
        maps = {}
        for seed, h in ((1, rough.rough_map(1)), (2, rough.rough_map(2)), (3, rough.rough_map(3)),
                        ("steep 4", rough.rough_map(4, rms_height=rough.STEEP_RMS_HEIGHT))):
            maps[seed] = os.path.join(t, "rough_%s.npy" % str(seed).replace(" ", "_"))
            np.save(maps[seed], h)
            print("# rough map %s: 256^2 on 1 m, rms height %.2g mm, rms slope %.3g, %.0f%% of the curvature variance "
                  "above a quarter of Nyquist" % (seed, 1e3 * np.std(h), rough.rms_slope(h, 1.0),
                                                   100 * rough.curvature_share_above(h, 1.0)))
        os.chdir(t)
        test_rays_converge_to_beams(t, maps[1])
        test_point_sun(t, maps[1])
        test_against_truth(t, maps)
        test_refined_build(t, maps[2])
        test_flat_rays(t)
    return status()


if __name__ == "__main__":
    sys.exit(main())
