"""A straightforward NumPy caustic table: the yardstick of make bench.

Same model as caustab (angular spectrum, complex128), written the obvious
way: one fft2, then per depth a transfer function, an ifft2 and |psi|^2,
the table collected in memory and saved as .npy. Prints the seconds spent
in the depth loop (transforms only) as "compute_seconds S".
usage: numpy_build.py HEIGHTS.npy TILE WAVELENGTH Z0 Z1 COUNT OUT.npy
"""
import sys
import time
import numpy as np


def main():
    hpath, tile, lam, z0, z1, count, out = sys.argv[1:8]
    h = np.load(hpath)
    tile, lam, z0, z1, count = float(tile), float(lam), float(z0), float(z1), int(count)
    n, ior = h.shape[0], 1.333
    k = 2 * np.pi / lam
    spec = np.fft.fft2(np.exp(1j * k * (ior - 1) / ior * h))
    f = np.fft.fftfreq(n, d=tile / n) * 2 * np.pi
    kx, ky = np.meshgrid(f, f)
    kz = np.sqrt((k * k - kx**2 - ky**2).astype(complex))
    table = np.empty((count, n, n), dtype=np.float32)
    t0 = time.perf_counter()
    for i, z in enumerate(np.linspace(z0, z1, count)):
        table[i] = np.abs(np.fft.ifft2(spec * np.exp(1j * z * (kz - k)))) ** 2
    print("compute_seconds %.6f" % (time.perf_counter() - t0))
    np.save(out, table)


if __name__ == "__main__":
    main()
