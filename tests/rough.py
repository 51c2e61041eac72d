"""Rough height maps for the tests and the scripts: periodic, band-limited
to the grid's Nyquist frequency, random phases and Gaussian amplitudes, an
isotropic P(k) ~ k^-5 out to Nyquist (the curvature spectrum k^4 P(k) k
then flat: three quarters of the curvature variance above a quarter of
Nyquist), scaled to an rms height; and the error measure of the fidelity
checks: rms(blur(a) - blur(b)) / std(blur(b)), blur a periodic Gaussian of
sigma 1 pixel. Debian's NumPy; test glue."""
import numpy as np


# the steep map's rms height: rms slope 0.18 on 256^2 over 1 m (the default's 2.5 mm gives 0.023)
STEEP_RMS_HEIGHT = 2.5e-3 * 0.2 / 0.023


def rough_map(seed, n=256, tile=1.0, rms_height=2.5e-3):
    rng = np.random.default_rng(seed)
    k = 2 * np.pi * np.fft.fftfreq(n, tile / n)
    kx, ky = np.meshgrid(k, k)
    kk = np.hypot(kx, ky)
    nyquist = np.pi * n / tile
    band = (kk > 0) & (kk <= nyquist) & (np.abs(kx) < nyquist) & (np.abs(ky) < nyquist)  # no Nyquist bin
    amp = np.where(band, np.where(kk > 0, kk, 1.0) ** -2.5, 0.0)
    spec = amp * (rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n)))
    h = np.real(np.fft.ifft2(spec))
    return h * rms_height / np.std(h)


def curvature_share_above(h, tile, fraction=0.25):
    """The share of the curvature variance above fraction x Nyquist."""
    n = h.shape[0]
    k = 2 * np.pi * np.fft.fftfreq(n, tile / n)
    kx, ky = np.meshgrid(k, k)
    kk = np.hypot(kx, ky)
    power = np.abs(np.fft.fft2(h)) ** 2 * kk ** 4
    return float(power[kk > fraction * np.pi * n / tile].sum() / power.sum())


def rms_slope(h, tile):
    n = h.shape[0]
    k = 2 * np.pi * np.fft.fftfreq(n, tile / n)
    kx, ky = np.meshgrid(k, k)
    f = np.fft.fft2(h)
    gx, gy = np.real(np.fft.ifft2(1j * kx * f)), np.real(np.fft.ifft2(1j * ky * f))
    return float(np.sqrt(np.mean(gx ** 2 + gy ** 2)))


def blur(a, sigma=1.0):
    """Periodic Gaussian blur of the last two axes (sigma in pixels)."""
    n0, n1 = a.shape[-2], a.shape[-1]
    f0, f1 = np.fft.fftfreq(n0), np.fft.fftfreq(n1)
    g = np.exp(-2 * (np.pi * sigma) ** 2 * (f0[:, None] ** 2 + f1[None, :] ** 2))
    return np.real(np.fft.ifft2(np.fft.fft2(a) * g))


def error(a, truth):
    """rms(blur(a) - blur(truth)) / std(blur(truth)), per leading index."""
    ba, bt = blur(np.asarray(a, float)), blur(np.asarray(truth, float))
    axes = (-2, -1)
    return np.sqrt(np.mean((ba - bt) ** 2, axis=axes)) / np.std(bt, axis=axes)
