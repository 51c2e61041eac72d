#!/usr/bin/python3
"""tests/fidelity_truth.py SOURCE ELEVATION AZIMUTH OUT.npy [RAYS [RINGS [TILE
[DEPTHS]]]]: the sunlight truth of a height map -- SOURCE a seed of
tests/rough.py's rough maps (256^2 on a 1 m tile), or a map.npy [m] on a
tile of TILE m (default 1) -- at DEPTHS (comma-separated, default 0.15,
0.4, 0.8, 1.5 and 2.5 m), made apart from caustab: Snell-exact rays
from the map's trigonometric interpolant (RAYS x RAYS a pixel, default 12),
for sun directions spread over the disk of radius 0.2665 degrees (RINGS
rings of 6 k points around the centre, default 5: 91 directions, each the
centre of an equal share of the disk's area), every ray binned by the
share of a tent of half width 1/RAYS of a pixel about it in each pixel (a
sample: the mean irradiance over its pixel's square, as RAYS grows),
each direction's table relative to a flat surface under that direction
and the directions averaged with the weight of their horizontal
irradiance, sin(elevation). Written as float32 (depths, N, N). Slow (a few
minutes): the tests read the tables shipped in tests/data/, which this
script made (the commands: tests/data/README).
"""
import math
import sys

import numpy as np

import rough

N, TILE, IOR, RADIUS = 256, 1.0, 1.333, 0.2665
DEPTHS = (0.15, 0.4, 0.8, 1.5, 2.5)


def interpolant(h, s):
    """Heights and slopes at the S N x S N points j / (S N) of the tile:
    the spectrum zero-padded (the Nyquist bin split between +/-)."""
    n = h.shape[0]
    m = s * n
    f = np.fft.fft2(h)
    big = np.zeros((m, m), complex)
    half = n // 2
    idx = np.r_[0:half, m - half:m]
    src = np.r_[0:half, n - half:n]
    big[np.ix_(idx, idx)] = f[np.ix_(src, src)]
    # the Nyquist row and column (at m - half), split between the two signs
    big[m - half, :] *= 0.5
    big[half, :] = big[m - half, :]
    big[:, m - half] *= 0.5
    big[:, half] = big[:, m - half]
    big *= (m / n) ** 2
    k = 2 * np.pi * np.fft.fftfreq(m, TILE / m)
    kx, ky = np.meshgrid(k, k)
    return (np.real(np.fft.ifft2(big)), np.real(np.fft.ifft2(1j * kx * big)), np.real(np.fft.ifft2(1j * ky * big)))


def directions(elevation, azimuth, rings):
    """(elevation, azimuth) of points over the disk, equal areas."""
    out = [(0.0, 0.0)]
    total = 1 + 3 * rings * (rings + 1)
    for r in range(1, rings + 1):
        rho = RADIUS * math.sqrt((1 + 3 * r * (r - 1) + 3 * r) / total)  # the ring's middle by area
        for q in range(6 * r):
            phi = 2 * math.pi * (q + 0.5 * (r % 2)) / (6 * r)
            out.append((rho * math.cos(phi), rho * math.sin(phi)))
    # small offsets on the sky around the sun's centre (e up, a across)
    e0, a0 = math.radians(elevation), math.radians(azimuth)
    centre = np.array([math.cos(e0) * math.cos(a0), math.cos(e0) * math.sin(a0), math.sin(e0)])
    up = np.array([-math.sin(e0) * math.cos(a0), -math.sin(e0) * math.sin(a0), math.cos(e0)])
    across = np.cross(up, centre)
    dirs = []
    for de, da in out:
        v = centre + math.radians(de) * up + math.radians(da) * across
        dirs.append(v / np.linalg.norm(v))
    return dirs


def shares(u, half):
    """Pixel k = floor(start) and its share of a tent of half width half
    centred at u (pixels, pixel k the square about sample k)."""
    start = u + 0.5 - half
    k = np.floor(start)
    d = k + 1 - (u + 0.5)  # from the centre to the edge between k and k + 1
    left = np.where(d <= 0, (d + half) ** 2, 2 * half * half - (half - np.minimum(d, half)) ** 2) / (2 * half * half)
    return k.astype(np.int64) % N, np.clip(left, 0, 1)


def deposit(u, v, power, half):
    """The rays at (u, v) [pixels] binned by their tents' shares in the
    pixels: a ray lattice's count noise (binning points to the pixel they
    land in) would need far more rays to fall below the figures tested."""
    i, a = shares(u.ravel(), half)
    j, b = shares(v.ravel(), half)
    p = power.ravel()
    out = np.zeros(N * N)
    for di, wi in ((0, a), (1, 1 - a)):
        for dj, wj in ((0, b), (1, 1 - b)):
            out += np.bincount(((j + dj) % N) * N + (i + di) % N, weights=p * wi * wj, minlength=N * N)
    return out.reshape(N, N)


def truth(h, elevation, azimuth, rays=12, rings=5):
    z0, gx, gy = interpolant(h, rays)
    m = rays * N
    dx = TILE / N
    jj, ii = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    x0, y0 = ii * (TILE / m), jj * (TILE / m)
    norm = np.sqrt(1 + gx ** 2 + gy ** 2)
    nx, ny, nz = -gx / norm, -gy / norm, -1 / norm  # toward the air, in (x, y, depth)
    out = np.zeros((len(DEPTHS), N, N))
    weights = 0.0
    eta = 1 / IOR
    for toward in directions(elevation, azimuth, rings):
        d = -toward
        d[2] = -d[2]  # travel: away from the sun, down (depth positive)
        sin_e = toward[2]
        c1 = -(nx * d[0] + ny * d[1] + nz * d[2])
        power = np.where(c1 > 0, c1 * norm / sin_e, 0.0)  # per horizontal area, over a flat surface's
        c2 = np.sqrt(np.maximum(0, 1 - eta ** 2 * (1 - np.clip(c1, 0, 1) ** 2)))
        f = eta * np.clip(c1, 0, 1) - c2
        t0, t1, t2 = eta * d[0] + f * nx, eta * d[1] + f * ny, eta * d[2] + f * nz
        tx, ty = t0 / t2, t1 / t2
        for k, z in enumerate(DEPTHS):
            X, Y = x0 + (z + z0) * tx, y0 + (z + z0) * ty
            out[k] += sin_e * deposit(X / dx, Y / dx, power, 1.0 / rays)
        weights += sin_e
    return out / weights / (rays * rays)


def main():
    global N, TILE, DEPTHS
    source, elevation, azimuth, path = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
    rays = int(sys.argv[5]) if len(sys.argv) > 5 else 12
    rings = int(sys.argv[6]) if len(sys.argv) > 6 else 5
    TILE = float(sys.argv[7]) if len(sys.argv) > 7 else TILE
    DEPTHS = tuple(map(float, sys.argv[8].split(","))) if len(sys.argv) > 8 else DEPTHS
    h = np.load(source).astype(float) if source.endswith(".npy") else rough.rough_map(int(source), N, TILE)
    N = h.shape[0]
    np.save(path, truth(h, elevation, azimuth, rays, rings).astype(np.float32))


if __name__ == "__main__":
    main()
