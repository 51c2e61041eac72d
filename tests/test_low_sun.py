"""A low sun: waves that shadow each other (ray, beam).

- The shadowed share of Gaussian seas (random phases, a k^-4 spectrum on
  the tile, rms slope 0.17 and 0.23: Cox and Munk's clean sea under 5 and
  10 m/s) at elevations 5 .. 30 degrees, as `caustab plan --json` reports
  it, against a brute-force horizon made here (every sample marched toward
  the sun in quarter-sample steps, heights bilinear, up to where no crest
  can reach; a facet rising toward the sun as fast as the rays fall is in
  shadow), and against Smith's (1967) shadowing function for Gaussian
  slopes, 1 - S = 1 - (1 - erfc(nu) / 2) / (1 + Lambda(nu)), Lambda(nu) =
  (exp(-nu^2) / (sqrt(pi) nu) - erfc(nu)) / 2, nu = tan(e) / (sqrt(2)
  sigma), sigma the rms slope along the sun's azimuth (measured on the
  surface here). Smith takes the heights and slopes along the path as
  independent, which overestimates the illumination of a correlated
  surface (Bourlier, Saillard and Berginc, IEEE Trans. Antennas Propag.
  48, 437 (2000)): the tiles' share lies above Smith's (here by 9-36%,
  the mean of six seas 19% and 36% at 5 and 10 degrees), so where Smith
  gives 5% or more the share is checked to lie between Smith's and 1.5
  times it; in the tail (a few facets decide it) it is only printed. A
  tile holds no waves longer than itself: its sigma is the tile's, and so
  is Smith's share.
- Mean 1: without Fresnel the light a crest intercepts is the light its
  shadow lacks, so a table under a low sun has mean 1 (to the shadows'
  edges, placed within a cell: 2e-3) on these seas, beam and ray.
- The lit mask is the same for any thread count (tables byte for byte); a
  section (caustab slice) equals the table's row to float rounding; an
  animation records every frame's share in its sidecar, and the plan gives
  their largest and their mean.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

from pycheck import CT, check, status

N, TILE = 256, 2.0


def gaussian_sea(seed, rms_slope):
    """Random phases and Gaussian amplitudes, P(k) ~ k^-4 from the tile's
    longest wave to a quarter of Nyquist (smoothly cut), rms slope given."""
    rng = np.random.default_rng(seed)
    k = 2 * np.pi * np.fft.fftfreq(N, TILE / N)
    kx, ky = np.meshgrid(k, k)
    kk = np.hypot(kx, ky)
    kc = 0.25 * np.pi * N / TILE
    amp = np.where(kk > 0, kk, np.inf) ** -2 * np.exp(-(kk / kc) ** 4)
    spec = amp * (rng.standard_normal((N, N)) + 1j * rng.standard_normal((N, N)))
    h = np.real(np.fft.ifft2(spec))
    gx, gy = slopes(h)
    return h * rms_slope / math.sqrt(np.mean(gx ** 2 + gy ** 2))


def slopes(h):
    k = 2 * np.pi * np.fft.fftfreq(N, TILE / N)
    kx, ky = np.meshgrid(k, k)
    f = np.fft.fft2(h)
    return np.real(np.fft.ifft2(1j * kx * f)), np.real(np.fft.ifft2(1j * ky * f))


def brute_shadow(h, elevation, azimuth):
    """The share of the samples in shadow: marched in quarter-sample steps."""
    dx = TILE / N
    tan_e = math.tan(math.radians(elevation))
    s = np.array([math.cos(math.radians(azimuth)), math.sin(math.radians(azimuth))])
    gx, gy = slopes(h)
    dark = s[0] * gx + s[1] * gy >= tan_e
    step = dx / 4
    steps = int(math.ceil((h.max() - h.min()) / (tan_e * step))) + 1
    jj, ii = np.meshgrid(np.arange(N), np.arange(N), indexing="ij")
    for k in range(1, steps + 1):
        d = k * step
        x, y = ii + d * s[0] / dx, jj + d * s[1] / dx
        x0, y0 = np.floor(x), np.floor(y)
        fx, fy = x - x0, y - y0
        i0, j0 = x0.astype(int) % N, y0.astype(int) % N
        i1, j1 = (i0 + 1) % N, (j0 + 1) % N
        q = ((1 - fx) * (1 - fy) * h[j0, i0] + fx * (1 - fy) * h[j0, i1] + (1 - fx) * fy * h[j1, i0] +
             fx * fy * h[j1, i1])
        dark |= q - h > tan_e * d
    return float(dark.mean())


def smith_shadow(sigma, elevation):
    nu = math.tan(math.radians(elevation)) / (math.sqrt(2) * sigma)
    lam = 0.5 * (math.exp(-nu * nu) / (math.sqrt(math.pi) * nu) - math.erfc(nu))
    return 1 - (1 - 0.5 * math.erfc(nu)) / (1 + lam)


def ct(*args):
    return subprocess.run([CT, *args], capture_output=True, text=True)


def plan(*args):
    r = ct("plan", "--json", *args)
    return json.loads(r.stdout) if r.returncode == 0 else {"error": r.stderr}


def test_shares(t):
    azimuth = 30
    for seed, rms in ((1, 0.17), (2, 0.23)):
        h = gaussian_sea(seed, rms)
        path = os.path.join(t, "sea%d.npy" % seed)
        np.save(path, h)
        gx, gy = slopes(h)
        s = (math.cos(math.radians(azimuth)), math.sin(math.radians(azimuth)))
        sigma = float(np.std(s[0] * gx + s[1] * gy))
        for e in (5, 10, 20, 30):
            p = plan("--heightmap", path, "--tile", str(TILE), "--depths", "0.5", "--sun-elevation", str(e),
                     "--sun-azimuth", str(azimuth), "--sun-radius", "0")
            got = p.get("shadowed_share")
            brute, smith = brute_shadow(h, e, azimuth), smith_shadow(sigma, e)
            print("# rms slope %.2g (%.3g toward the sun), sun %g degrees: shadowed %.4f, brute force %.4f, Smith %.4f"
                  % (rms, sigma, e, got if got is not None else float("nan"), brute, smith))
            check(got is not None and abs(got - brute) <= 0.003 + 0.02 * brute,
                  "low sun: the shadowed share of a Gaussian sea (rms slope %.2g, %g degrees) is the brute-force "
                  "horizon's" % (rms, e), (got, brute, p.get("error")))
            if smith >= 0.05:
                check(got is not None and smith <= got <= 1.5 * smith,
                      "low sun: ... and above Smith's shadowing function's, within 1.5 times it (rms slope %.2g, %g "
                      "degrees)" % (rms, e), (got, smith))


def table(t, name, *args):
    path = os.path.join(t, name + ".npy")
    r = ct("build", "--quiet", *args, "-o", path)
    if r.returncode != 0:
        return None, r.stderr
    return np.load(path), json.load(open(os.path.join(t, name + ".json")))


def test_mean(t):
    for seed, rms in ((1, 0.17), (2, 0.23)):
        path = os.path.join(t, "sea%d.npy" % seed)
        for prop in ("beam", "ray"):
            worst, shares = 0, []
            for e in (5, 10, 20, 30):
                a, side = table(t, "mean", "--heightmap", path, "--tile", str(TILE), "--depths", "0.2,1", "--precision",
                                "double", "--propagator", prop, "--sun-elevation", str(e), "--sun-azimuth", "30")
                if a is None:
                    worst = float("inf")
                    break
                worst = max(worst, float(np.max(np.abs(a.reshape(2, -1).mean(axis=1) - 1))))
                shares.append(side["shadows"]["share"][0])
            print("# %s, rms slope %.2g: |mean - 1| at most %.2g at 5 .. 30 degrees (shadowed %s)"
                  % (prop, rms, worst, ", ".join("%.3f" % s for s in shares)))
            check(worst < 2e-3 and len(shares) == 4 and shares[0] > 0.05,
                  "low sun: %s tables keep mean 1 with shadows (rms slope %.2g, 5 .. 30 degrees)" % (prop, rms), worst)


def test_threads_sections_frames(t):
    common = ["--size", "128", "--depths", "0.1:1.5:6", "--sun-elevation", "8", "--sun-azimuth", "35"]
    table(t, "t1", *common, "--threads", "1")
    table(t, "t2", *common, "--threads", "2")
    one, two = (open(os.path.join(t, n + ".npy"), "rb").read() for n in ("t1", "t2"))
    s1, s2 = (json.load(open(os.path.join(t, n + ".json")))["shadows"] for n in ("t1", "t2"))
    check(one == two and s1 == s2 and s1["share"][0] > 0, "low sun: the table and its shadows the same for 1 and 2 threads",
          (s1, s2))
    tab = np.load(os.path.join(t, "t1.npy"))
    for axis, index in (("--y", 40), ("--x", 77)):
        r = ct("slice", "--quiet", *common, axis, repr(index / 128), "-o", os.path.join(t, "sec.npy"))
        sec = np.load(os.path.join(t, "sec.npy")) if r.returncode == 0 else None
        want = tab[:, index, :] if axis == "--y" else tab[:, :, index]
        err = float(np.max(np.abs(sec - want))) if sec is not None else float("inf")
        check(err < 1e-4, "low sun: a section %s equals the table's line (to float rounding)" % axis, (err, r.stderr))
    anim = ["--size", "64", "--depths", "0.5", "--loop", "2", "--frames", "4", "--sun-elevation", "7"]
    a, side = table(t, "anim", *anim)
    p = plan(*anim)
    share = side["shadows"]["share"] if side else []
    check(len(share) == 4 and min(share) > 0 and len(set(share)) > 1 and
          abs(p.get("shadowed_share", -1) - max(share)) < 1e-6 and abs(p.get("shadowed_mean", -1) - np.mean(share)) < 1e-6,
          "low sun: an animation's sidecar records each frame's shadowed share; the plan their largest and mean",
          (share, p.get("shadowed_share"), p.get("shadowed_mean")))


def test_plan_text(t):
    low = ct("plan", "--size", "128", "--depths", "1", "--sun-elevation", "6")
    high = ct("plan", "--size", "128", "--depths", "1", "--sun-elevation", "60")
    wave = ct("plan", "--size", "128", "--depths", "1", "--sun-elevation", "60", "--propagator", "asm")
    lines = [l for l in low.stdout.splitlines() if l.startswith("shadows")]
    check(len(lines) == 1 and "% of the surface in shadow" in lines[0] and "below" in lines[0] and
          "shadows     none: the sun at 60 degrees is above" in high.stdout and "shadows" not in wave.stdout,
          "low sun: caustab plan says how much is in shadow, that none is under a high sun, nothing for the waves",
          (lines, high.stdout[-300:]))


def main():
    with tempfile.TemporaryDirectory() as t:
        test_shares(t)
        test_mean(t)
        test_threads_sections_frames(t)
        test_plan_text(t)
    return status()


if __name__ == "__main__":
    sys.exit(main())
