#!/usr/bin/python3
"""scripts/low_sun.py SURFACE.npy TILE [ELEVATION ...]: the light budget of a
low sun on a height map (caustab's --surface-out), for docs/physics.md.

For each elevation (sun azimuth 0, toward +x) it marches every 4th sample
of the surface (heights bilinear, half-sample steps) and reports, of the
power a flat surface would take in:
  shadowed   the share of the surface in shadow (the horizon, as caustab's);
  T/T_flat   the lit facets' mean transmitted power (Fresnel at each facet's
             own incidence) over a flat surface's: what --fresnel changes in
             the mean;
  reflected  the light the lit facets reflect (Fresnel) that meets another
             wave on its way up -- it would enter the water there; caustab
             does not model it;
  re-meets   the light refracted into the water that meets the surface
             again from below (a trough deeper ahead than the ray falls),
             caustab does not model it either (it goes on straight down).
Debian's Python and NumPy; not in the product's path.
"""
import math
import sys

import numpy as np

N_WATER = 1.333


def fresnel_t(cos_i, n=N_WATER):
    cos_i = np.clip(cos_i, 0, 1)
    sin_t = np.sqrt(1 - cos_i ** 2) / n
    cos_t = np.sqrt(1 - sin_t ** 2)
    rs = (cos_i - n * cos_t) / (cos_i + n * cos_t)
    rp = (cos_t - n * cos_i) / (cos_t + n * cos_i)
    return 1 - 0.5 * (rs ** 2 + rp ** 2)


class Surface:
    def __init__(self, h, tile):
        self.h, self.n, self.dx = h, h.shape[0], tile / h.shape[0]
        k = 2 * np.pi * np.fft.fftfreq(self.n, self.dx)
        kx, ky = np.meshgrid(k, k)
        f = np.fft.fft2(h)
        self.gx = np.real(np.fft.ifft2(1j * kx * f))
        self.gy = np.real(np.fft.ifft2(1j * ky * f))

    def at(self, x, y):
        """Heights at (x, y) [m], bilinear, periodic."""
        u, v = x / self.dx, y / self.dx
        i0, j0 = np.floor(u), np.floor(v)
        fx, fy = u - i0, v - j0
        i0, j0 = i0.astype(int) % self.n, j0.astype(int) % self.n
        i1, j1 = (i0 + 1) % self.n, (j0 + 1) % self.n
        h = self.h
        return ((1 - fx) * (1 - fy) * h[j0, i0] + fx * (1 - fy) * h[j0, i1] + (1 - fx) * fy * h[j1, i0] +
                fx * fy * h[j1, i1])

    def meets(self, x, y, z, d, limit):
        """Whether rays from (x, y, z) along d (z up) cross the surface
        within horizontal distance limit [m]: marched in half-sample steps,
        each ray until it crosses or leaves the heights' range."""
        step = 0.5 * self.dx
        shape = np.shape(x)
        x, y, z = (np.ravel(v) for v in (x, y, z))
        d = [np.ravel(np.broadcast_to(np.asarray(c, float), shape)) for c in d]
        hlen = np.hypot(d[0], d[1])
        per = np.where(hlen > 1e-12, 1 / np.maximum(hlen, 1e-12), 0)  # path length per meter sideways
        side = np.sign(z - self.at(x, y))
        hit = np.zeros(x.shape, bool)
        live = np.flatnonzero(hlen > 1e-12)
        lo, hi = self.h.min(), self.h.max()
        k = 0
        while live.size and k * step < limit:
            k += 1
            s = k * step * per[live]
            zz = z[live] + s * d[2][live]
            q = self.at(x[live] + s * d[0][live], y[live] + s * d[1][live])
            crossed = np.sign(zz - q) != side[live]
            hit[live[crossed]] = True
            rise = d[2][live]
            out = ((rise > 0) & (zz > hi)) | ((rise < 0) & (zz < lo))
            live = live[~crossed & ~out]
        return hit.reshape(shape)


def budget(surf, elevation, sub=4):
    e = math.radians(elevation)
    sun = np.array([-math.cos(e), 0.0, -math.sin(e)])  # direction of travel (z up)
    idx = np.arange(0, surf.n, sub)
    jj, ii = np.meshgrid(idx, idx, indexing="ij")
    x, y = ii * surf.dx, jj * surf.dx
    h, gx, gy = surf.h[jj, ii], surf.gx[jj, ii], surf.gy[jj, ii]
    norm = np.sqrt(1 + gx ** 2 + gy ** 2)
    nrm = np.stack([-gx / norm, -gy / norm, 1 / norm])  # toward the air
    cos_i = -(sun[0] * nrm[0] + sun[1] * nrm[1] + sun[2] * nrm[2])
    power = 1 - (math.cos(e) / math.sin(e)) * gx  # per horizontal area, over flat
    span = float(surf.h.max() - surf.h.min())
    # the horizon: toward the sun (+x), rising above the ray back to it
    up = np.array([math.cos(e), 0.0, math.sin(e)])
    lit = (cos_i > 0) & ~surf.meets(x, y, h + 1e-12, up, span / math.tan(e) + surf.dx)
    w = np.where(lit, power, 0)
    t = fresnel_t(cos_i)
    t_flat = float(fresnel_t(np.array(math.sin(e))))
    # reflected: d - 2 (d . n) n, upward; does it meet a wave on the way up?
    dn = sun[0] * nrm[0] + sun[1] * nrm[1] + sun[2] * nrm[2]
    r = np.stack([sun[k] - 2 * dn * nrm[k] for k in range(3)])
    refl_hit = surf.meets(x, y, h + 1e-12, r, 2 * surf.n * surf.dx) & lit & (r[2] > 0)
    # refracted: Snell in vector form; does it meet the surface from below?
    eta = 1 / N_WATER
    c2 = np.sqrt(1 - eta ** 2 * (1 - np.clip(cos_i, 0, 1) ** 2))
    tr = np.stack([eta * sun[k] + (eta * np.clip(cos_i, 0, 1) - c2) * nrm[k] for k in range(3)])
    fall = -tr[2] / np.maximum(np.hypot(tr[0], tr[1]), 1e-12)
    deep = lit & (fall < 1.5 * float(np.max(np.hypot(surf.gx, surf.gy))))  # only these can meet it
    below_hit = np.zeros(lit.shape, bool)
    if deep.any():
        below_hit[deep] = surf.meets(x[deep], y[deep], h[deep] - 1e-12, tr[:, deep], 2 * surf.n * surf.dx)
    total = w.mean()
    return {
        "shadowed": 1 - lit.mean(),
        "T/T_flat": float((w * t).mean() / t_flat),
        "T_flat": t_flat,
        "reflected": float((w * (1 - t) * refl_hit).mean() / total),
        "re-meets": float((w * t * below_hit).mean() / (w * t).mean()),
    }


def main():
    h = np.load(sys.argv[1]).astype(np.float64)
    h = h.reshape(h.shape[-2], h.shape[-1]) if h.ndim > 2 else h
    surf = Surface(h, float(sys.argv[2]))
    print("elevation  shadowed  T/T_flat  (T_flat)  reflected onto waves  refracted meeting it again")
    for a in sys.argv[3:] or ["5", "10", "20", "30", "60"]:
        b = budget(surf, float(a))
        print("%6s     %7.4f   %7.4f   (%.4f)   %8.4f              %8.4f" % (
            a, b["shadowed"], b["T/T_flat"], b["T_flat"], b["reflected"], b["re-meets"]))


if __name__ == "__main__":
    main()
