"""caustab tonemap and the surface's time scale, against independent
references:
- an RGB and a gray EXR written by OpenImageIO, tone mapped by caustab,
  equal NumPy's evaluation of the documented curve (Reinhard's extended
  operator on BT.709 luminance, hue kept, then the sRGB transfer curve)
  to one 8-bit step; the PNG is 8-bit RGB tagged sRGB;
- bad input: a missing file, a non-PNG output, a bad number: exit 2, one
  line, nothing at the output path;
- --speed S: the water at time t under speed S is the water at S t under
  speed 1 (the exported heights), and speed changes the table;
- --surface-out NAME.exr: channel Y holds the heights as float32, with the
  attributes tile, dx and time, and --heightmap NAME.exr builds the very
  table that NumPy's float32 rounding of the .npy heights builds; the
  normal map is the unit normal of the heights' spectral gradient.
Prints PASS/FAIL lines.
"""
import os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, check, needs, status


def write_exr(path, px):
    import OpenImageIO as oiio
    h, w, c = px.shape
    out = oiio.ImageOutput.create(path)
    spec = oiio.ImageSpec(w, h, c, "float")
    if c == 1:
        spec.channelnames = ("Y",)
    out.open(path, spec)
    out.write_image(px.astype(np.float32))
    out.close()


def read_png(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    px = np.asarray(inp.read_image(0, 0, 0, spec.nchannels, oiio.UINT8)).reshape(spec.height, spec.width, -1)
    cs = spec.get_string_attribute("oiio:ColorSpace")
    inp.close()
    return px, cs


def reference(rgb, exposure, white):
    v = np.clip(np.nan_to_num(rgb), 0, None) * 2.0 ** exposure
    lum = v @ np.array([0.2126, 0.7152, 0.0722])
    safe = np.where(lum > 0, lum, 1)
    mapped = np.minimum(lum * (1 + lum / white ** 2) / (1 + lum), 1)
    out = v * (mapped / safe)[..., None]
    peak = out.max(axis=-1)
    k = np.where(peak > 1, (1 - mapped) / np.where(peak > mapped, peak - mapped, 1), 1)
    out = np.where((peak > 1)[..., None], mapped[..., None] + (out - mapped[..., None]) * k[..., None], out)
    out[lum <= 0] = 0
    enc = np.where(out <= 0.0031308, 12.92 * out, 1.055 * np.power(np.maximum(out, 0), 1 / 2.4) - 0.055)
    return np.round(255 * enc)


def check_surface_exr(t):
    import OpenImageIO as oiio
    run = lambda *a: subprocess.run([CT, "build", "--quiet", "--size", "64", "--tile", "0.5", "--depths", "0.2,0.6"]
                                    + list(a), capture_output=True, text=True)
    r = run("--time", "0.75", "-o", t + "/e.npy", "--surface-out", t + "/w.exr")
    r2 = run("--time", "0.75", "-o", t + "/e2.npy", "--surface-out", t + "/w.npy")
    if r.returncode or r2.returncode:
        return check(False, "--surface-out .exr: builds", r.stderr)
    h = np.load(t + "/w.npy")
    inp = oiio.ImageInput.open(t + "/w.exr")
    spec = inp.spec()
    y = np.asarray(inp.read_image(0, 0, 0, 1, oiio.FLOAT)).reshape(spec.height, spec.width)
    attrs = {k: spec.getattribute(k) for k in ("tile", "dx", "time")}
    inp.close()
    check(list(spec.channelnames) == ["Y"] and np.array_equal(y, h.astype(np.float32)) and
          attrs == {"tile": 0.5, "dx": 0.5 / 64, "time": 0.75},
          "--surface-out .exr: Y = the heights in float32, attributes tile, dx, time", (spec.channelnames, attrs))
    np.save(t + "/h32.npy", h.astype(np.float32).astype(np.float64))
    a = run("--heightmap", t + "/w.exr", "-o", t + "/from_exr.npy")
    b = run("--heightmap", t + "/h32.npy", "-o", t + "/from_npy.npy")
    ok = a.returncode == 0 and b.returncode == 0
    check(ok and np.array_equal(np.load(t + "/from_exr.npy"), np.load(t + "/from_npy.npy")),
          "--heightmap NAME.exr builds the table of the float32-rounded heights, bit for bit", a.stderr + b.stderr)
    inp = oiio.ImageInput.open(t + "/w.normal.exr")
    nrm = np.asarray(inp.read_image(0, 0, 0, 3, oiio.FLOAT)).reshape(64, 64, 3).astype(float)
    inp.close()
    k = np.fft.fftfreq(64, d=0.5 / 64) * 2 * np.pi
    H = np.fft.fft2(h)
    hx = np.real(np.fft.ifft2(H * 1j * k[None, :]))
    hy = np.real(np.fft.ifft2(H * 1j * k[:, None]))
    want = np.stack([-hx, -hy, np.ones_like(h)], axis=2)
    want /= np.linalg.norm(want, axis=2, keepdims=True)
    err = np.abs(nrm - want).max()
    check(err < 1e-5, "--surface-out: NAME.normal.exr is the unit normal (-h_x, -h_y, 1)/|.| of the heights (NumPy FFT)",
          err)


def main():
    if not needs("tonemap: EXRs of another writer, PNGs read back", "OpenImageIO"):
        return status()
    t = tempfile.mkdtemp()
    rng = np.random.default_rng(3)
    rgb = np.exp(rng.normal(-1, 1.6, (40, 50, 3)))  # 0.01 .. 30: shadows to caustic peaks
    rgb[0, :3] = [[0, 0, 0], [50, 0.1, 0.1], [1e4, 1e4, 1e4]]  # black, a saturated red, far past white
    write_exr(t + "/rgb.exr", rgb)
    for exposure, white in ((0, 8), (-1.5, 4)):
        r = subprocess.run([CT, "tonemap", t + "/rgb.exr", "-o", t + "/rgb.png", "--exposure", str(exposure),
                            "--white", str(white)], capture_output=True, text=True)
        got, cs = read_png(t + "/rgb.png") if r.returncode == 0 else (None, "")
        ok = got is not None and got.shape == rgb.shape
        err = np.abs(got.astype(float) - reference(rgb.astype(np.float32).astype(float), exposure, white)).max() if ok else -1
        check(ok and err <= 1 and cs.lower().startswith("srgb"),
              "tonemap: RGB equals the documented curve (NumPy) to 1/255 (exposure %g, white %g), sRGB 8-bit"
              % (exposure, white), "%s %s %s" % (err, cs, r.stderr))
    gray = rgb[..., 1:2]
    write_exr(t + "/gray.exr", gray)
    r = subprocess.run([CT, "tonemap", t + "/gray.exr", "-o", t + "/gray.png", "--quiet"], capture_output=True, text=True)
    got, _ = read_png(t + "/gray.png") if r.returncode == 0 else (None, "")
    ref = reference(np.repeat(gray, 3, axis=2), 0, 8)
    check(got is not None and np.abs(got.astype(float) - ref).max() <= 1 and r.stderr == "",
          "tonemap: a gray (Y) EXR maps as R = G = B = Y; --quiet is silent", r.stderr)

    bad = [("a missing input", [t + "/missing.exr", "-o", t + "/m.png"], t + "/m.png", "missing.exr"),
           ("a .tif output", [t + "/rgb.exr", "-o", t + "/m.tif"], t + "/m.tif", ".png"),
           ("--white 0", [t + "/rgb.exr", "-o", t + "/m.png", "--white", "0"], t + "/m.png", "--white: 0: must be > 0"),
           ("--exposure x", [t + "/rgb.exr", "-o", t + "/m.png", "--exposure", "x"], t + "/m.png", "number")]
    for label, args, path, word in bad:
        r = subprocess.run([CT, "tonemap"] + args, capture_output=True, text=True)
        lines = r.stderr.strip().splitlines()
        check(r.returncode == 2 and len(lines) == 1 and word in lines[0] and not os.path.exists(path),
              "tonemap: refuses %s with one line naming it, exit 2, nothing written" % label,
              "%d %r" % (r.returncode, r.stderr))

    def heights(tag, *flags):
        r = subprocess.run([CT, "build", "--quiet", "--size", "64", "--depth", "0.5", "-o", "%s/%s.npy" % (t, tag),
                            "--surface-out", "%s/%s_h.npy" % (t, tag)] + list(flags), capture_output=True, text=True)
        return (np.load("%s/%s_h.npy" % (t, tag)), np.load("%s/%s.npy" % (t, tag))) if r.returncode == 0 else (None, None)
    ha, ta = heights("a", "--speed", "0.25", "--time", "2")
    hb, tb = heights("b", "--speed", "1", "--time", "0.5")
    hc, tc = heights("c", "--speed", "1", "--time", "2")
    ok = ha is not None and hb is not None and hc is not None
    check(ok and np.abs(ha - hb).max() < 1e-12 * np.abs(hb).max() + 1e-15 and np.abs(ha - hc).max() > 1e-3 * np.abs(hc).max(),
          "--speed 0.25 at t = 2 s is the water of speed 1 at t = 0.5 s, not at 2 s",
          (np.abs(ha - hb).max(), np.abs(ha - hc).max()) if ok else "")
    check_surface_exr(t)
    r = subprocess.run([CT, "build", "--quiet", "--speed", "0", "-o", t + "/z.npy"], capture_output=True, text=True)
    check(r.returncode == 2 and "--speed" in r.stderr and not os.path.exists(t + "/z.npy"),
          "--speed 0 is refused (exit 2), nothing written", r.stderr)
    return status()


if __name__ == "__main__":
    sys.exit(main())
