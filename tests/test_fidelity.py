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
- The sunlight truth (tests/data/, made by tests/fidelity_truth.py: rays
  12 x 12 a pixel from the map's interpolant, each binned by its tent's
  shares, the pixel means; a point sun, and 91 directions over the sun's
  disk): under a point sun beam 8 x 8 is within 0.005 of it at every depth
  0.15 .. 2.5 m, overhead and at 50 / 30; with the disk the beams' errors
  are printed (the accuracy table) and 2 x 2 is nearer than 1 x 1 at every
  depth. The default within 0.03 (the refinement) is still to come.
- A flat map gives 1 in every pixel at S = 1 (the bilinear splat), 3
  and 4 (the rays' tents, 1/S apart, add up to 1 everywhere).
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

import rough
from pycheck import CT, check, status

DEPTHS = (0.15, 0.4, 0.8, 1.5, 2.5)
SUNS = (("overhead", []), ("sun 50 / 30", ["--sun-elevation", "50", "--sun-azimuth", "30"]))


def table(t, name, *args):
    path = os.path.join(t, name + ".npy")
    r = subprocess.run([CT, "build", "--quiet", "--precision", "double", "--depths", ",".join(map(str, DEPTHS)),
                        *args, "-o", path], capture_output=True, text=True)
    return np.load(path) if r.returncode == 0 else None


def test_rays_converge_to_beams(t, hm):
    for label, sun in SUNS:
        errors = {}
        for s in (2, 4, 8, 16):
            common = ["--heightmap", hm, "--tile", "1", "--rays", str(s), *sun]
            beam, ray = table(t, "beam", *common), table(t, "ray", "--propagator", "ray", *common)
            errors[s] = rough.error(ray, beam) if beam is not None and ray is not None else np.full(len(DEPTHS), np.inf)
            print("# %s, ray %2d x %-2d against beam %2d x %-2d at %s m: %s" % (
                label, s, s, s, s, " ".join(map(str, DEPTHS)), " ".join("%.4f" % e for e in errors[s])))
        falling = all(np.all(errors[b] < errors[a]) for a, b in ((2, 4), (4, 8), (8, 16)))
        check(falling and np.all(errors[16] < 0.02),
              "fidelity: ray S x S converges to beam S x S on a rough map (%s): falls with S, within 0.02 at 16" % label,
              {s: np.round(e, 4).tolist() for s, e in errors.items()})


TRUTHS = (("overhead", [], "truth_rough1_overhead.npy", "truth_rough1_point.npy"),
          ("sun 50 / 30", ["--sun-elevation", "50", "--sun-azimuth", "30"], "truth_rough1_sun50.npy",
           "truth_rough1_point50.npy"))


def test_against_truth(t, hm):
    """The beams against the shipped sunlight truth (tests/fidelity_truth.py).
    A point sun: beam 8 x 8 within 0.005 of the rays' truth at every depth
    (the geometry). The disk: the table printed (the README's accuracy
    table), refinement helping at every depth (2 x 2 below 1 x 1); what is
    left past 4 x 4 is the disk's blur of the pixel means."""
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
    for label, sun, disk_name, point_name in TRUTHS:
        point = np.load(os.path.join(here, point_name)).astype(float)
        a = table(t, "beam", "--heightmap", hm, "--tile", "1", "--rays", "8", "--sun-radius", "0", *sun)
        e = rough.error(a, point) if a is not None else np.full(len(DEPTHS), np.inf)
        print("# rough map, %s, a point sun: beam 8 x 8 against the truth at %s m: %s" % (
            label, " ".join(map(str, DEPTHS)), " ".join("%.4f" % v for v in e)))
        check(np.all(e < 0.005), "fidelity: on a rough map (%s, a point sun) beam 8 x 8 is within 0.005 of the "
              "Snell-exact rays' truth at 0.15 .. 2.5 m" % label, np.round(e, 4).tolist())
        disk = np.load(os.path.join(here, disk_name)).astype(float)
        errors = {}
        for s in (1, 2, 4, 8):
            a = table(t, "beam", "--heightmap", hm, "--tile", "1", "--rays", str(s), *sun)
            errors[s] = rough.error(a, disk) if a is not None else np.full(len(DEPTHS), np.inf)
            print("# rough map, %s, the sun's disk: beam %d x %d against the truth at %s m: %s" % (
                label, s, s, " ".join(map(str, DEPTHS)), " ".join("%.3f" % v for v in errors[s])))
        check(np.all(errors[2] < errors[1]), "fidelity: on a rough map (%s, the sun's disk) beam 2 x 2 is nearer the "
              "truth than beam 1 x 1 at every depth" % label, {s: np.round(v, 4).tolist() for s, v in errors.items()})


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
        hm = os.path.join(t, "rough.npy")
        h = rough.rough_map(1)
        np.save(hm, h)
        print("# rough map: 256^2 on 1 m, rms height %.2g mm, rms slope %.3g, %.0f%% of the curvature variance above a "
              "quarter of Nyquist" % (1e3 * np.std(h), rough.rms_slope(h, 1.0), 100 * rough.curvature_share_above(h, 1.0)))
        test_rays_converge_to_beams(t, hm)
        test_against_truth(t, hm)
        test_flat_rays(t)
    return status()


if __name__ == "__main__":
    sys.exit(main())
