"""caustab against an independent NumPy implementation and reader.

The .npy files are read with numpy.load (not our code); the reference is a
straightforward complex128 NumPy angular-spectrum propagator written from
docs/physics.md alone. Also: the JSON sidecar, the 4D animation layout, the PNG
heightmap path (a 16-bit PNG written here byte by byte) and the evanescent
warning. Prints PASS/FAIL lines for tests/run.sh.
"""
import json, os, struct, subprocess, sys, tempfile, zlib
import numpy as np

from pycheck import CT, ROOT, check, needs, status


def build(*args):
    r = subprocess.run([CT, "build", "--quiet", *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    return r


def reference(h, tile, lam, ior, depths):
    """|IFFT(FFT(exp(i k (n-1)/n h)) H(z))|^2, H exact with evanescent bins."""
    n = h.shape[0]
    k = 2 * np.pi / lam
    psi0 = np.exp(1j * k * (ior - 1) / ior * h)
    spec = np.fft.fft2(psi0)
    f = np.fft.fftfreq(n, d=tile / n) * 2 * np.pi
    kx, ky = np.meshgrid(f, f)
    q2 = kx**2 + ky**2
    kz = np.sqrt((k * k - q2).astype(complex))
    out = []
    for z in depths:
        H = np.exp(1j * z * (kz - k))  # evanescent: kz imaginary
        out.append(np.abs(np.fft.ifft2(spec * H)) ** 2)
    return np.array(out)


def write_exr(path, h, fmt="float", channels=("Y",), origin=(0, 0), tiled=False):
    """An EXR heightmap written by OpenImageIO (not our writer)."""
    import OpenImageIO as oiio
    spec = oiio.ImageSpec(h.shape[1], h.shape[0], len(channels), fmt)
    spec.channelnames = channels
    spec.x, spec.y = origin
    spec.full_x, spec.full_y = origin
    spec.attribute("compression", "zip")
    if tiled:
        spec.tile_width = spec.tile_height = 32
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    out.write_image(np.repeat(h[:, :, None], len(channels), axis=2).astype(np.float32))
    out.close()


def test_exr_heightmaps(t, h, want):
    """EXR heightmaps (meters) give the table of the same heights as .npy."""
    args = ["--depths", "0.2,0.6", "--precision", "double"]
    h32 = h.astype(np.float32)  # what a FLOAT file holds
    for name, kw, heights in (("float Y", {}, h32), ("HALF Y", {"fmt": "half"}, h.astype(np.float16)),
                              ("RGB, R read", {"channels": ("R", "G", "B")}, h32),
                              ("data window at (5, 7)", {"origin": (5, 7)}, h32),
                              ("one channel named height", {"channels": ("height",)}, h32)):
        path = os.path.join(t, "h_%s.exr" % name.split()[0].replace(",", ""))
        write_exr(path, h, **kw)
        np.save(os.path.join(t, "h_ref.npy"), heights.astype(np.float64))
        build("--heightmap", path, *args, "-o", os.path.join(t, "e.npy"))
        build("--heightmap", os.path.join(t, "h_ref.npy"), *args, "-o", os.path.join(t, "e_ref.npy"))
        got, ref = np.load(os.path.join(t, "e.npy")), np.load(os.path.join(t, "e_ref.npy"))
        check(rel_l2(got, ref) < 1e-12 and (name.startswith("HALF") or rel_l2(got, want) < 1e-6),
              "EXR heightmap (%s, OpenImageIO) equals the .npy of its heights" % name, rel_l2(got, ref))
    bad = (("tiled", {"tiled": True}, h, "tiled"), ("not square", {}, h[:, :48], "square"),
           ("NaN", {}, np.where(np.arange(64)[None, :] == 9, np.nan, h), "finite"),
           ("no Y or R", {"channels": ("G", "B")}, h, "none is Y or R"))
    for name, kw, heights, msg in bad:
        path = os.path.join(t, "bad.exr")
        write_exr(path, heights, **kw)
        r = subprocess.run([CT, "build", "--heightmap", path, "--depth", "0.1", "-o", os.path.join(t, "bad.npy")],
                           capture_output=True, text=True)
        check(r.returncode == 2 and msg in r.stderr and "bad.exr" in r.stderr and
              not os.path.exists(os.path.join(t, "bad.npy")), "EXR heightmap %s: exit 2, says why" % name, r.stderr)


def rel_l2(a, b):
    return float(np.linalg.norm((a - b).ravel()) / np.linalg.norm(b.ravel()))


def smooth_random(n, seed, rms):
    rng = np.random.default_rng(seed)
    f = np.fft.fftfreq(n) * n
    kx, ky = np.meshgrid(f, f)
    spec = (rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))) * np.exp(-(kx**2 + ky**2) / 60.0)
    h = np.real(np.fft.ifft2(spec))
    return h / h.std() * rms


def write_png16(path, values):
    """Grayscale (h x w) or RGB (h x w x 3) 16-bit PNG, no filter, from a uint16 array."""
    rows = b"".join(b"\x00" + v.astype(">u2").tobytes() for v in values)
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    h, w = values.shape[:2]
    colour = 2 if values.ndim == 3 else 0
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, colour, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)


def test_rgb_heightmaps(t, gray, table):
    """An RGB height map is read as the luminance of its samples (a gray one saved as RGB gives the gray
    table exactly), with a note; the heights checked through --surface-out against the luminance here."""
    write_png16(os.path.join(t, "g3.png"), np.repeat(gray[:, :, None], 3, axis=2))
    r = subprocess.run([CT, "build", "--heightmap", os.path.join(t, "g3.png"), "--height-scale", "0.01",
                        "--depths", "0.2,0.6", "--precision", "double", "-o", os.path.join(t, "g3.npy")],
                       capture_output=True, text=True)
    check(r.returncode == 0 and np.array_equal(np.load(os.path.join(t, "g3.npy")), table)
          and "luminance" in r.stderr and "g3.png" in r.stderr,
          "a gray height map saved as RGB gives the gray one's table exactly, with a note", r.stderr.strip())
    rng = np.random.default_rng(4)
    rgb = rng.integers(0, 65536, size=(64, 64, 3)).astype(np.uint16)
    write_png16(os.path.join(t, "c3.png"), rgb)
    build("--heightmap", os.path.join(t, "c3.png"), "--height-scale", "0.002", "--depth", "0.3",
          "--surface-out", os.path.join(t, "c3h.npy"), "-o", os.path.join(t, "c3.npy"))
    want = (0.2126 * rgb[:, :, 0] + 0.7152 * rgb[:, :, 1] + 0.0722 * rgb[:, :, 2]) / 65535 * 0.002
    got = np.load(os.path.join(t, "c3h.npy"))
    check(np.abs(got - want).max() < 1e-15, "RGB height map: heights = (0.2126 R + 0.7152 G + 0.0722 B) / 65535 x scale",
          np.abs(got - want).max())


def main():
    t = tempfile.mkdtemp()
    n, tile, ior = 128, 0.5, 1.333
    h = smooth_random(n, 4, 0.002)
    hp = os.path.join(t, "h.npy")
    np.save(hp, h)
    depths = [0.0, 0.05, 0.3, 1.0, 4.0]
    dspec = ",".join(str(z) for z in depths)
    lam = 0.0011  # > 2 dx: some bins are evanescent, the reference keeps them
    ref = reference(h, tile, lam, ior, depths)

    for prec, tol in (("double", 1e-11), ("float", 1e-5)):
        out = os.path.join(t, "t_%s.npy" % prec)
        build("--heightmap", hp, "--tile", str(tile), "--depths", dspec, "--wavelength", str(lam),
              "--propagator", "asm", "--sun", "0", "--precision", prec, "-o", out)
        a = np.load(out)
        want_dtype = np.float64 if prec == "double" else np.float32
        check(a.shape == (len(depths), n, n) and a.dtype == want_dtype, "npy layout (%s)" % prec,
              "shape %s dtype %s" % (a.shape, a.dtype))
        e = rel_l2(a.astype(np.float64), ref)
        print("# %s vs NumPy complex128 reference: rel L2 %.3g" % (prec, e))
        check(e <= tol, "table equals the NumPy reference (%s)" % prec, "rel L2 %.3g > %g" % (e, tol))

    side = json.load(open(os.path.join(t, "t_double.json")))
    ok = (side["n"] == n and abs(side["dx"] - tile / n) < 1e-15 and side["depths"] == depths
          and abs(side["wavelength"] - lam) < 1e-15 and side["ior"] == ior
          and side["surface"]["kind"] == "heightmap" and side["surface"]["heightmap"] == hp
          and side["layout"] == "[depth][y][x]" and "version" in side)
    check(ok, "sidecar JSON records the parameters", json.dumps(side)[:300])

    # row j is y: a heightmap varying along y only gives a table varying along y only
    hy = np.repeat(np.cos(2 * np.pi * 4 * np.arange(n) / n)[:, None], n, axis=1) * 0.003
    np.save(os.path.join(t, "hy.npy"), hy)
    build("--heightmap", os.path.join(t, "hy.npy"), "--depth", "0.4", "--precision", "double",
          "-o", os.path.join(t, "ty.npy"))
    a = np.load(os.path.join(t, "ty.npy"))[0]
    check(np.ptp(a, axis=1).max() < 1e-9 and np.ptp(a, axis=0).max() > 0.1,
          "axis order [y][x] follows the heightmap", "x range %.3g y range %.3g" % (np.ptp(a, axis=1).max(), np.ptp(a, axis=0).max()))

    # PNG heightmap: value / 65535 * scale meters, same table as the npy
    rng = np.random.default_rng(1)
    v = (smooth_random(64, 9, 1.0) * 8000 + 32768).clip(0, 65535).astype(np.uint16)
    write_png16(os.path.join(t, "h.png"), v)
    np.save(os.path.join(t, "hpng.npy"), v.astype(np.float64) / 65535 * 0.01)
    build("--heightmap", os.path.join(t, "h.png"), "--height-scale", "0.01", "--depths", "0.2,0.6",
          "--precision", "double", "-o", os.path.join(t, "p1.npy"))
    build("--heightmap", os.path.join(t, "hpng.npy"), "--depths", "0.2,0.6",
          "--precision", "double", "-o", os.path.join(t, "p2.npy"))
    a, b = np.load(os.path.join(t, "p1.npy")), np.load(os.path.join(t, "p2.npy"))
    check(rel_l2(a, b) < 1e-12, "16-bit PNG heightmap equals its npy", "rel L2 %.3g" % rel_l2(a, b))
    side = json.load(open(os.path.join(t, "p1.json")))["surface"]
    check(side == {"kind": "heightmap", "heightmap": os.path.join(t, "h.png"), "height_scale": 0.01},
          "a PNG heightmap's sidecar records the file and its height scale, nothing else (no wind, no seed)", side)
    test_rgb_heightmaps(t, v, a)

    if needs("reference: EXR heightmaps written by another writer", "OpenImageIO"):
        test_exr_heightmaps(t, v.astype(np.float64) / 65535 * 0.01, b)

    # animation: (frames, depths, N, N), frames differ, one loop
    out = os.path.join(t, "anim.npy")
    build("--size", "64", "--depths", "0.1:0.5:3", "--loop", "2", "--frames", "4", "-o", out)
    a = np.load(out)
    side = json.load(open(os.path.join(t, "anim.json")))
    check(a.shape == (4, 3, 64, 64) and side["layout"] == "[frame][depth][y][x]" and side["times"] == [0, 0.5, 1, 1.5],
          "animation layout (frames, depths, N, N)", "shape %s times %s" % (a.shape, side["times"]))
    check(rel_l2(a[1], a[0]) > 1e-3, "animation frames differ", "frames equal")
    # a still at t = T equals frame 0 (auto picks the same wavelength for
    # one frame as for the whole animation of a looped surface)
    build("--size", "64", "--depths", "0.1:0.5:3", "--loop", "2", "--time", "2", "-o", os.path.join(t, "t2.npy"))
    c = np.load(os.path.join(t, "t2.npy"))
    check(np.array_equal(c, a[0]), "caustics loop exactly: I(t = T) == I(0)", "rel L2 %.3g" % rel_l2(c, a[0]))

    # --out-size --out-filter band: the band-limited downsample equals a low-passed full table
    build("--size", "128", "--depths", "0.3,0.9", "--precision", "double", "-o", os.path.join(t, "full.npy"))
    build("--size", "128", "--depths", "0.3,0.9", "--precision", "double", "--out-size", "32", "--out-filter", "band",
          "-o", os.path.join(t, "small.npy"))
    full, small = np.load(os.path.join(t, "full.npy")), np.load(os.path.join(t, "small.npy"))
    F = np.fft.fft2(full)
    keep = np.zeros((128, 128), bool)
    idx = np.r_[0:16, 128 - 15:128]
    keep[np.ix_(idx, idx)] = True
    want = np.array([np.real(np.fft.ifft2(np.where(keep, f, 0)))[::4, ::4] for f in F])
    meta = json.load(open(os.path.join(t, "small.json")))
    check(small.shape == (2, 32, 32) and rel_l2(small, want) < 1e-12 and meta["simulation_n"] == 128
          and abs(meta["dx"] - 1 / 32) < 1e-15, "--out-size 32 equals the low-passed 128 table",
          "rel L2 %.3g" % rel_l2(small, want))
    check(rel_l2(small, full[:, ::4, ::4]) > 1e-3, "and differs from plain decimation (|psi|^2 has 2x the bandwidth)",
          rel_l2(small, full[:, ::4, ::4]))

    # --out-size by area (the default): each output pixel the mean of the
    # full table over its square, centred on its sample; made here on a
    # common grid of 2 M cells a table pixel, where both pixel grids' edges
    # fall on cell edges
    def area_mean(a, m, axis):
        n = a.shape[axis]
        fine = np.roll(np.repeat(a, 2 * m, axis=axis), -m, axis=axis)  # cell c covers [c, c+1) / (2 m) - 1/2
        fine = np.roll(fine, n, axis=axis)  # output pixel I: cells [(2 I - 1) n, (2 I + 1) n) + ... from 0
        shape = list(fine.shape)
        shape[axis:axis + 1] = [m, 2 * n]
        return fine.reshape(shape).mean(axis=axis + 1)

    for m in (32, 48):
        out = os.path.join(t, "area%d.npy" % m)
        build("--size", "128", "--depths", "0.3,0.9", "--precision", "double", "--out-size", str(m), "-o", out)
        got = np.load(out)
        want = area_mean(area_mean(full, m, 2), m, 1)
        meta = json.load(open(os.path.join(t, "area%d.json" % m)))
        check(got.shape == (2, m, m) and rel_l2(got, want) < 1e-12 and meta["out_filter"] == "area",
              "--out-size %d (area, the default): each pixel the full table's mean over its square" % m,
              "rel L2 %.3g" % rel_l2(got, want))
        check(abs(got.mean() - full.mean()) < 1e-12 * full.mean() and got.min() >= 0,
              "--out-size %d (area): the mean kept, nothing below 0" % m, (got.mean(), full.mean(), got.min()))
    # beside the sharp foci of the default beam the band filter rings below 0; area does not
    build("--size", "256", "--depths", "1.2", "--rms-slope", "0.12", "--out-size", "64", "-o", os.path.join(t, "a.npy"))
    build("--size", "256", "--depths", "1.2", "--rms-slope", "0.12", "--out-size", "64", "--out-filter", "band",
          "-o", os.path.join(t, "b.npy"))
    a, b = np.load(os.path.join(t, "a.npy")), np.load(os.path.join(t, "b.npy"))
    print("# a steep ocean at 1.2 m, 256 -> 64: lowest value %.3g (area), %.3g (band)" % (a.min(), b.min()))
    check(a.min() >= 0 and b.min() < 0, "a steep ocean's beam downsampled: area >= 0 where band rings below 0",
          (a.min(), b.min()))

    # evanescent energy warning at a long wavelength on a rough screen
    r = subprocess.run([CT, "build", "--surface", "step", "--amplitude", "0.03", "--size", "64", "--depth", "0.1",
                        "--propagator", "asm", "--wavelength", "0.06", "-o", os.path.join(t, "ev.npy")],
                       capture_output=True, text=True)
    check(r.returncode == 0 and "evanescent" in r.stderr, "warns of evanescent energy", r.stderr)
    return status()


if __name__ == "__main__":
    sys.exit(main())
