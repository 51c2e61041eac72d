"""Real sunlight: caustab's geometric and default builds against a ray truth
made here, independently of the library.

The truth: the pool-like surface of the issue (caustab's ocean, 256^2 on a
1 m tile, rms height 2.5 mm, written by --surface-out); its trigonometric
interpolant sampled on a grid 9 times finer than the table (np.fft zero
padding, done here); every ray
refracted by Snell's law in vector form at the true normal, for the sun
overhead and obliquely, carrying the power its facet intercepts; traced to
each depth and splatted bilinearly into a grid 3 times finer, whose 3 x 3
blocks give each table pixel's mean irradiance. The sun's disk: the ray
image is convolved with the disk's own image on the plane at that depth,
made by tracing 2000 directions spread over the disk through a flat
surface (tilt invariance; not the library's analytic ellipse). Errors are
relative L2 after a Gaussian blur of one pixel (sigma), as in the issue.
The surface written by --surface-out and read back by --heightmap gives
the same table, bit for bit.

Also: --fresnel (a flat surface still 1, a rough one's mean near 1) and
--irradiance (E sin(e) T(flat) times the relative table, T from the Fresnel
equations written here).

Checked: the beam (refined to its estimate, job/refine.c) and the default
build (no method flags) within 0.03 of the truth at 0.15 .. 2.5 m for both
suns; the uniform beam 1 x 1 (--rays 1) within 0.03 overhead and 0.05
obliquely, 2 x 2 within 0.03; a flat surface
gives exactly 1 under any sun; tables are bitwise identical for 1 and 2
threads; caustab slice of a beam build equals the table's row.
Prints PASS/FAIL lines for tests/run.sh.
"""
import json, os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, check, status

N, TILE, IOR = 256, 1.0, 1.333
DEPTHS = [0.15, 0.4, 0.8, 1.5, 2.5]
SUN_RADIUS = 0.2665


def interpolant(h, s):
    """h, dh/dx, dh/dy on the s-times finer grid (spectrum zero padded)."""
    n, m = h.shape[0], h.shape[0] * s
    H = np.fft.fft2(h)
    keep = (n - 1) // 2
    big = np.zeros((m, m), complex)
    idx = np.r_[0:keep + 1, -keep:0]
    big[np.ix_(idx % m, idx % m)] = H[np.ix_(idx % n, idx % n)]
    k = np.fft.fftfreq(m, TILE / m) * 2 * np.pi
    kx, ky = np.meshgrid(k, k)
    scale = (m / n) ** 2
    return [np.real(np.fft.ifft2(big * f)) * scale for f in (1, 1j * kx, 1j * ky)]


def sun_direction(elevation, azimuth):
    e, a = np.radians(elevation), np.radians(azimuth)
    return np.array([-np.cos(e) * np.cos(a), -np.cos(e) * np.sin(a), np.sin(e)])  # (x, y, depth), travelling


def refract(d, gx, gy):
    """Snell in vector form at the normal (-gx, -gy, -1)/|.| (toward the air):
    lateral travel per meter of depth, and the intercepted power relative to flat."""
    norm = np.sqrt(1 + gx ** 2 + gy ** 2)
    nx, ny, nz = -gx / norm, -gy / norm, -1 / norm
    c1 = -(nx * d[0] + ny * d[1] + nz * d[2])
    eta = 1 / IOR
    c2 = np.sqrt(1 - eta ** 2 * (1 - c1 ** 2))
    f = eta * c1 - c2
    t = [eta * d[i] + f * c for i, c in enumerate((nx, ny, nz))]
    return t[0] / t[2], t[1] / t[2], c1 * norm / d[2]


def splat(x, y, w, m):
    """Bilinear splat of weights at positions (fine pixels) into an m x m periodic grid."""
    fx, fy = np.floor(x), np.floor(y)
    ax, ay = x - fx, y - fy
    i0, j0 = fx.astype(np.int64) % m, fy.astype(np.int64) % m
    i1, j1 = (i0 + 1) % m, (j0 + 1) % m
    out = np.zeros(m * m)
    for ii, jj, ww in ((i0, j0, (1 - ax) * (1 - ay)), (i1, j0, ax * (1 - ay)), (i0, j1, (1 - ax) * ay),
                       (i1, j1, ax * ay)):
        out += np.bincount((jj * m + ii).ravel(), (w * ww).ravel(), m * m)
    return out.reshape(m, m)


def disk_kernel(elevation, azimuth, z, m):
    """The sun disk's image at depth z through a flat surface, on the m grid."""
    d0 = sun_direction(elevation, azimuth)
    tx0, ty0, _ = refract(d0, np.zeros(1), np.zeros(1))
    # directions on the disk: 2000 points of a sunflower spiral (uniform in area)
    i = np.arange(2000) + 0.5
    r, th = np.radians(SUN_RADIUS) * np.sqrt(i / 2000), np.pi * (3 - np.sqrt(5)) * i
    e = np.radians(elevation)
    up = np.array([-np.sin(e) * np.cos(np.radians(azimuth)), -np.sin(e) * np.sin(np.radians(azimuth)), -np.cos(e)])
    side = np.cross(d0, up)
    dirs = (np.cos(r)[:, None] * d0 + np.sin(r)[:, None] * (np.cos(th)[:, None] * up + np.sin(th)[:, None] * side))
    tx, ty, _ = refract(dirs.T, np.zeros(len(i)), np.zeros(len(i)))
    px = m / TILE
    return splat((tx - tx0) * z * px, (ty - ty0) * z * px, np.full(len(i), 1 / len(i)), m)


def convolve(a, k):
    return np.real(np.fft.ifft2(np.fft.fft2(a) * np.fft.fft2(k)))


def truth(h, elevation, azimuth):
    """Mean irradiance of each table pixel at every depth, relative to flat."""
    s, fine = 9, 3
    hh, gx, gy = interpolant(h, s)
    tx, ty, power = refract(sun_direction(elevation, azimuth), gx, gy)
    assert power.min() > 0
    m, px = N * fine, N * fine / TILE
    j, i = np.mgrid[0:N * s, 0:N * s]
    out = []
    for z in DEPTHS:
        x = i * (fine / s) + (z + hh) * tx * px
        y = j * (fine / s) + (z + hh) * ty * px
        img = splat(x, y, power * (fine / s) ** 2, m)
        img = convolve(img, disk_kernel(elevation, azimuth, z, m))
        img = np.roll(np.roll(img, 1, 0), 1, 1)  # table pixel i = fine pixels 3i - 1 .. 3i + 1
        out.append(img.reshape(N, fine, N, fine).mean(axis=(1, 3)))
    return np.array(out)


def blur(a, sigma=1.0):
    f = np.fft.fftfreq(a.shape[-1])
    kx, ky = np.meshgrid(f, f)
    return np.real(np.fft.ifft2(np.fft.fft2(a) * np.exp(-2 * np.pi ** 2 * (kx ** 2 + ky ** 2) * sigma ** 2)))


def error(a, b):
    return np.linalg.norm(blur(a) - blur(b)) / np.linalg.norm(blur(b))


def build(t, name, *args):
    out = os.path.join(t, name + ".npy")
    r = subprocess.run([CT, "build", "--quiet", *args, "-o", out], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    return np.load(out).astype(float)


def main():
    t = tempfile.mkdtemp()
    depths = ",".join(str(z) for z in DEPTHS)
    hm = os.path.join(t, "h.npy")
    made = build(t, "made", "--size", str(N), "--tile", str(TILE), "--rms-height", "0.0025", "--depths", depths,
                 "--surface-out", hm)
    h = np.load(hm)
    print("# pool-like surface: %d^2, rms height %.2f mm" % (N, h.std() * 1e3))
    common = ["--heightmap", hm, "--tile", str(TILE), "--depths", depths]
    check(np.array_equal(build(t, "again", *common), made), "--surface-out .npy read back by --heightmap: the same table")
    for label, elevation, azimuth in (("overhead", 90, 0), ("elevation 50, azimuth 30", 50, 30)):
        sun = ["--sun-elevation", str(elevation), "--sun-azimuth", str(azimuth)]
        ref = truth(h, elevation, azimuth)
        rows = {"beam": build(t, "beam", *common, *sun, "--propagator", "beam", "--sun-radius", str(SUN_RADIUS)),
                "beam 1x1": build(t, "beam1", *common, *sun, "--propagator", "beam", "--rays", "1"),
                "beam 2x2": build(t, "beam2", *common, *sun, "--propagator", "beam", "--rays", "2"),
                "default": build(t, "default", *common, *sun),
                "ray 1": build(t, "ray", *common, *sun, "--propagator", "ray", "--sun-radius", str(SUN_RADIUS)),
                "asm auto": build(t, "asm", *common, *sun, "--propagator", "asm", "--sun-radius", str(SUN_RADIUS))}
        for name, table in rows.items():
            errs = [error(table[k], ref[k]) for k in range(len(DEPTHS))]
            print("# %s, %s: error vs the ray truth at %s m: %s" % (label, name, depths,
                                                                     " ".join("%.4f" % e for e in errs)))
            if name == "beam":
                check(max(errs) <= 0.03, "beam (refined) within 0.03 of sunlight, %s" % label, errs)
            if name == "beam 1x1":
                limit = 0.03 if elevation == 90 else 0.05
                check(max(errs) <= limit, "beam 1 x 1 within %g of sunlight, %s" % (limit, label), errs)
            if name == "beam 2x2":
                check(max(errs) <= 0.03, "beam, 2 x 2 cells per pixel, within 0.03 of sunlight, %s" % label, errs)
            if name == "default":
                check(max(errs) <= 0.03, "the default build within 0.03 of sunlight, %s" % label, errs)
        check(all(abs(v.mean(axis=(1, 2)) - 1).max() < 1e-5 for k, v in rows.items() if k != "asm auto"),
              "geometric tables keep mean 1 (%s)" % label, [v.mean() for v in rows.values()])

    flat = os.path.join(t, "flat.npy")
    np.save(flat, np.zeros((64, 64)))
    for elevation in (90, 35):
        f = build(t, "flat_table", "--heightmap", flat, "--depths", "0,0.7,4", "--propagator", "beam",
                  "--precision", "double", "--sun-elevation", str(elevation), "--sun-azimuth", "120", "--sun", "0")
        check(np.abs(f - 1).max() < 1e-12, "a flat surface gives 1 everywhere (beam, elevation %d)" % elevation,
              np.abs(f - 1).max())

    # Fresnel transmittance: a flat surface still gives exactly 1; a rough one
    # transmits about as much (the mean moves by well under 1%)
    f = build(t, "flat_fresnel", "--heightmap", flat, "--depth", "0.5", "--precision", "double", "--fresnel",
              "--sun-elevation", "30")
    check(np.abs(f - 1).max() < 1e-12, "--fresnel: a flat surface still gives 1", np.abs(f - 1).max())
    plain = build(t, "plain", *common, "--sun-elevation", "30", "--precision", "double")
    fres = build(t, "fres", *common, "--sun-elevation", "30", "--precision", "double", "--fresnel")
    check(abs(fres.mean() - 1) < 1e-2 and 1e-4 < np.abs(fres - plain).max() / plain.max() < 0.1,
          "--fresnel: each beam weighted by its facet's transmittance", (fres.mean(), np.abs(fres - plain).max()))
    # absolute units: E sin(e) T(flat), T from the Fresnel equations here
    e, E = np.radians(30), 1000.0
    ci = np.sin(e)
    ct = np.sqrt(1 - (1 - ci ** 2) / IOR ** 2)
    rs, rp = ((ci - IOR * ct) / (ci + IOR * ct)) ** 2, ((ct - IOR * ci) / (ct + IOR * ci)) ** 2
    absolute = build(t, "absolute", *common, "--sun-elevation", "30", "--precision", "double", "--irradiance", str(E))
    want = E * np.sin(e) * (1 - (rs + rp) / 2)
    ratio = absolute / plain
    check(np.abs(ratio - want).max() < 1e-9 * want, "--irradiance: E sin(e) T(flat) times the relative table",
          (ratio.min(), ratio.max(), want))

    one = build(t, "t1", *common, "--threads", "1", "--sun-elevation", "60")
    two = build(t, "t2", *common, "--threads", "2", "--sun-elevation", "60")
    check(np.array_equal(one, two), "beam tables are bitwise identical for 1 and 2 threads")

    sl = os.path.join(t, "line.npy")
    r = subprocess.run([CT, "slice", "--quiet", *common, "--y", str(37 * TILE / N), "-o", sl],
                       capture_output=True, text=True)
    table = build(t, "t3", *common)
    err = (float((np.abs(np.load(sl).astype(np.float64) - table[:, 37, :]) / table[:, 37, :].max(axis=1, keepdims=True)).max())
           if r.returncode == 0 else np.inf)
    check(err <= 1e-6, "caustab slice of the default (beam) build equals the table's row to float rounding "
          "(its rows drawn alone, the disk summed directly)", (err, r.stderr))
    return status()


if __name__ == "__main__":
    sys.exit(main())
