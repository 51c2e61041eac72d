"""Colour tables (--channels rgb), checked against mono builds and read back
by independent readers.

- each channel equals a mono build run with that channel's --ior, bit for
  bit: beams, rays, and the waves (given the colour build's common
  wavelength, which is chosen for the most refracting channel);
- the sidecar lists the channels with their wavelengths and water's index
  there, and the layout [depth][y][x][channel];
- EXR: channels R, G, B (OpenImageIO) equal to the .npy; PNG: 16-bit RGB;
  VDB: a FloatGrid "density" equal to the BT.709 luminance and a Vec3SGrid
  "Cd" equal to the channels (pyopenvdb); df3: the luminance, within one
  16-bit step (decoded here from the format's definition);
- bad combinations are refused with a message naming the flag;
- a list of wavelengths (--channels 443,532,670): each channel equals a mono
  build with water's index there (Quan and Fry, typed here) and the
  particles' scattering scaled as (550 / nm)^1, within float rounding; the
  sidecar, .npy (depths, N, N, C; one wavelength keeps its axis), EXR
  channels named "670nm" (OpenImageIO), VDB one FloatGrid a channel plus
  "density", their mean (pyopenvdb); PNG and df3 refuse 2 channels and
  take 3; out of range, fractional, repeated and too many refused;
- salinity: --salinity 35 (and --preset sea) gives every channel sea
  water's index at its wavelength (Quan and Fry's salinity term, typed
  here) and the mono table the index at 589.3 nm (1.3394, the preset's);
  --ior still wins for mono; 40 per mille refused.
Prints PASS/FAIL lines.
"""
import json, os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, check, needs, status

LUMA = np.array([0.2126, 0.7152, 0.0722])


def build(t, name, *args):
    out = os.path.join(t, name)
    r = subprocess.run([CT, "build", "--quiet", *args, "-o", out], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    return out


def read_oiio(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    pix = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    inp.close()
    return spec, np.asarray(pix).reshape(spec.height, spec.width, spec.nchannels)


def test_channels_equal_mono(t):
    common = ["--size", "64", "--depths", "0.1:1.2:4", "--sun-elevation", "70"]
    for prop in ("beam", "ray", "asm"):
        rgb = np.load(build(t, "rgb_%s.npy" % prop, *common, "--propagator", prop, "--channels", "rgb"))
        side = json.load(open(os.path.join(t, "rgb_%s.json" % prop)))
        ok = rgb.shape == (4, 64, 64, 3)
        for c, ch in enumerate(side["channels"]):
            extra = ["--wavelength", repr(side["wavelength"])] if prop == "asm" else []
            mono = np.load(build(t, "mono_%s_%d.npy" % (prop, c), *common, "--propagator", prop,
                                 "--ior", repr(ch["ior"]), *extra))
            ok = ok and np.array_equal(rgb[..., c], mono)
        check(ok, "%s: each colour channel equals a mono build with its ior" % prop, rgb.shape)
        spread = np.abs(rgb[..., 0] - rgb[..., 2]).max()
        check(spread > 1e-3, "%s: the channels differ (dispersion)" % prop, spread)


def test_sidecar(t):
    side = json.load(open(os.path.join(t, "rgb_beam.json")))
    names = [c["name"] for c in side["channels"]]
    nm = [c["wavelength_nm"] for c in side["channels"]]
    ior = [c["ior"] for c in side["channels"]]
    check(side["layout"] == "[depth][y][x][channel]" and names == ["R", "G", "B"] and nm == [611.4, 549.1, 464.2]
          and ior[0] < ior[1] < ior[2] and all(1.33 < v < 1.34 for v in ior),
          "sidecar: channels R, G, B with their wavelengths and water's index", side.get("channels"))


def test_readers(t):
    out = build(t, "c.npy", "--size", "48", "--depths", "0.2:0.8:3", "--channels", "rgb")
    table = np.load(out)
    stem = out[:-4]
    build(t, "c.exr", "--size", "48", "--depths", "0.2:0.8:3", "--channels", "rgb")
    build(t, "c.png", "--size", "48", "--depths", "0.2:0.8:3", "--channels", "rgb")
    build(t, "c.vdb", "--size", "48", "--depths", "0.2:0.8:3", "--channels", "rgb")
    build(t, "d.df3", "--size", "48", "--depths", "0.2:0.8:3", "--channels", "rgb")
    spec, px = read_oiio(stem + ".d0001.exr")
    check(tuple(spec.channelnames) == ("R", "G", "B") and np.array_equal(px, table[1]),
          "EXR: channels R, G, B equal the npy (OpenImageIO)", spec.channelnames)
    spec, px = read_oiio(stem + ".d0001.png")
    check(spec.nchannels == 3 and str(spec.format) == "uint16" and px.std(axis=(0, 1)).min() > 0,
          "PNG: 16-bit RGB", (spec.nchannels, str(spec.format)))
    import pyopenvdb as vdb
    grids, _ = vdb.readAll(stem + ".vdb")
    by = {g.name: g for g in grids}
    check(set(by) == {"density", "Cd"} and isinstance(by["Cd"], vdb.Vec3SGrid),
          "VDB: a density grid and a Vec3SGrid Cd", sorted(by))
    dens, cd = by["density"].getConstAccessor(), by["Cd"].getConstAccessor()
    worst_d = worst_c = 0
    for (i, j, k) in ((0, 0, 0), (5, 17, 1), (47, 3, 2), (20, 40, 2)):
        worst_d = max(worst_d, abs(dens.getValue((i, j, k)) - float(LUMA @ table[k, j, i])))
        worst_c = max(worst_c, np.abs(np.array(cd.getValue((i, j, k))) - table[k, j, i]).max())
    check(worst_d < 1e-6 and worst_c == 0, "VDB: density is the luminance, Cd the channels (pyopenvdb)",
          (worst_d, worst_c))
    raw = open(os.path.join(t, "d.df3"), "rb").read()
    dims = [int.from_bytes(raw[2 * i:2 * i + 2], "big") for i in range(3)]
    vox = np.frombuffer(raw[6:], ">u2").reshape(dims[2], dims[1], dims[0]).astype(float)
    lum = table @ LUMA
    want = lum / lum.max() * 65535
    check(dims == [48, 48, 3] and np.abs(vox - want).max() <= 0.52,  # rounding, plus float32 luminance
          "df3: the luminance, within one 16-bit step", np.abs(vox - want).max())


def test_info(t):
    out = build(t, "anim.npy", "--size", "32", "--channels", "rgb", "--loop", "1", "--frames", "2", "--depths", "0:1:3")
    a = np.load(out)
    r = subprocess.run([CT, "info", out], capture_output=True, text=True)
    check(a.shape == (2, 3, 32, 32, 3) and "2 x 3 x 32 x 32 x 3 [frame][depth][y][x][channel]" in r.stdout,
          "an animated colour table: (frames, depths, N, N, 3), and caustab info names its axes", r.stdout[:200])


def test_refusals(t):
    for args, pattern, name in ((["--channels", "rgb", "--ior", "1.34"], "--ior is for mono", "--ior with rgb"),
                                (["--channels", "blue"], "accepted mono, rgb", "unknown channel set")):
        r = subprocess.run([CT, "build", "--size", "32", *args, "-o", os.path.join(t, "x.npy")],
                           capture_output=True, text=True)
        check(r.returncode == 2 and pattern in r.stderr and not os.path.exists(os.path.join(t, "x.npy")),
              "refused: %s" % name, r.stderr)
    r = subprocess.run([CT, "slice", "--size", "32", "--channels", "rgb", "--y", "0.1", "-o", os.path.join(t, "s.npy")],
                       capture_output=True, text=True)
    check(r.returncode == 2 and "slice is mono" in r.stderr, "refused: a colour slice", r.stderr)


def quan_fry(nm, t=20.0, s=0.0):
    """Water's index (Quan and Fry 1995), typed here from the paper."""
    return (1.31405 + (1.779e-4 - 1.05e-6 * t + 1.6e-8 * t * t) * s - 2.02e-6 * t * t
            + (15.868 + 0.01155 * s - 0.00423 * t) / nm - 4382.0 / nm ** 2 + 1.1455e6 / nm ** 3)


def test_wavelengths(t):
    common = ["--size", "48", "--depths", "0.5:4:3", "--sun-elevation", "65", "--water", "coastal", "--sky", "none"]
    table = np.load(build(t, "w.npy", *common, "--channels", "443,532,670"))
    side = json.load(open(os.path.join(t, "w.json")))
    nm = [c["wavelength_nm"] for c in side["channels"]]
    names = [c["name"] for c in side["channels"]]
    iors = [c["ior"] for c in side["channels"]]
    check(table.shape == (3, 48, 48, 3) and nm == [670, 532, 443] and names == ["670nm", "532nm", "443nm"]
          and all(abs(i - quan_fry(w)) < 1e-12 for i, w in zip(iors, nm)),
          "wavelengths: (depths, N, N, 3), longest first, named by nm, water's index at each", (table.shape, names))
    worst = 0
    for c, w in enumerate(nm):
        mono = np.load(build(t, "wm%d.npy" % c, *common, "--ior", repr(iors[c]),
                             "--water-scattering", repr(0.219 * 550.0 / w)))
        worst = max(worst, np.abs(table[..., c] - mono).max())
    check(worst < 1e-5, "wavelengths: each channel is a mono build with its index and scattering (550/nm)", worst)
    spread = np.abs(table[..., 0] - table[..., 2]).max()
    check(spread > 1e-2, "wavelengths: the channels differ (index and scattering)", spread)
    one = np.load(build(t, "w1.npy", *common, "--channels", "532"))
    check(one.shape == (3, 48, 48, 1) and np.abs(one[..., 0] - table[..., 1]).max() < 1e-6,
          "one wavelength keeps its channel axis and equals that channel of the list", one.shape)


def test_wavelength_readers(t):
    common = ["--size", "32", "--depths", "0.5:2:3", "--water", "coastal", "--channels", "443,532,670"]
    table = np.load(build(t, "wr.npy", *common))
    build(t, "wr.exr", *common)
    spec, px = read_oiio(os.path.join(t, "wr.d0001.exr"))
    order = [["670nm", "532nm", "443nm"].index(n) for n in spec.channelnames]
    check(sorted(spec.channelnames) == ["443nm", "532nm", "670nm"] and np.array_equal(px, table[1][..., order]),
          "EXR: a channel a wavelength, named 443nm .. 670nm, equal to the npy (OpenImageIO)", spec.channelnames)
    build(t, "wr.vdb", *common)
    import pyopenvdb as vdb
    grids, _ = vdb.readAll(os.path.join(t, "wr.vdb"))
    by = {g.name: g for g in grids}
    ok = set(by) == {"density", "670nm", "532nm", "443nm"} and all(g.valueTypeName == "float" for g in grids)
    worst = 0
    for name, ref in [("density", table.mean(axis=3))] + [(n, table[..., c]) for c, n in
                                                           enumerate(["670nm", "532nm", "443nm"])]:
        a = np.zeros((32, 32, 3), np.float32)
        by[name].copyToArray(a)
        worst = max(worst, np.abs(np.transpose(a, (2, 1, 0)) - ref).max())
    check(ok and worst < 1e-6, "VDB: a FloatGrid a wavelength and density their mean (pyopenvdb)", (sorted(by), worst))
    for ext in ("png", "df3"):
        r = subprocess.run([CT, "build", "--quiet", "--size", "32", "--channels", "443,532", "-o",
                            os.path.join(t, "two." + ext)], capture_output=True, text=True)
        check(r.returncode == 2 and "1 or 3 channels" in r.stderr and "has 2 channels" in r.stderr
              and not os.path.exists(os.path.join(t, "two." + ext)),
              "%s refuses 2 channels, saying why" % ext, r.stderr)
    build(t, "three.png", *common)
    spec, _ = read_oiio(os.path.join(t, "three.d0000.png"))
    check(spec.nchannels == 3, "PNG takes 3 wavelengths as RGB, longest first", spec.nchannels)


def test_wavelength_refusals(t):
    for arg, pattern in (("300", "whole nanometres 400 .. 700"), ("532.5", "whole nanometres"),
                         ("532,532", "given twice"), (",".join(str(400 + 10 * i) for i in range(9)), "more than 8"),
                         ("532,", "comma separated")):
        r = subprocess.run([CT, "build", "--size", "32", "--channels", arg, "-o", os.path.join(t, "x.npy")],
                           capture_output=True, text=True)
        check(r.returncode == 2 and pattern in r.stderr and "--channels" in r.stderr
              and not os.path.exists(os.path.join(t, "x.npy")), "refused: --channels %s" % arg, r.stderr)
    r = subprocess.run([CT, "build", "--size", "32", "--channels", "443,532", "--ior", "1.34", "-o",
                        os.path.join(t, "x.npy")], capture_output=True, text=True)
    check(r.returncode == 2 and "--ior is for mono" in r.stderr, "refused: --ior with wavelengths", r.stderr)


def test_salinity(t):
    ok = True
    for args in (["--salinity", "35", "--channels", "rgb"], ["--preset", "sea", "--size", "64", "--channels",
                                                             "443,532,670"]):
        build(t, "sal.npy", "--size", "32", "--depths", "0.5", *args)
        side = json.load(open(os.path.join(t, "sal.json")))
        ok = ok and all(abs(c["ior"] - quan_fry(c["wavelength_nm"], 20, 35)) < 1e-12 for c in side["channels"])
    build(t, "salm.npy", "--size", "32", "--depths", "0.5", "--salinity", "35")
    mono = json.load(open(os.path.join(t, "salm.json")))["ior"]
    build(t, "sali.npy", "--size", "32", "--depths", "0.5", "--salinity", "35", "--ior", "1.34")
    given = json.load(open(os.path.join(t, "sali.json")))["ior"]
    check(ok and abs(mono - quan_fry(589.3, 20, 35)) < 1e-12 and abs(mono - 1.3394) < 1e-4 and given == 1.34,
          "--salinity 35 (and --preset sea): sea water's index a channel, 1.3394 mono at 589.3 nm; --ior wins",
          (mono, given))
    r = subprocess.run([CT, "build", "--size", "32", "--salinity", "40", "-o", os.path.join(t, "x.npy")],
                       capture_output=True, text=True)
    check(r.returncode == 2 and "--salinity: 40: accepted 0 (fresh) .. 35" in r.stderr, "refused: --salinity 40",
          r.stderr)


def main():
    t = tempfile.mkdtemp()
    test_channels_equal_mono(t)
    test_sidecar(t)
    if needs("colour: the readers' checks", "OpenImageIO", "pyopenvdb"):
        test_readers(t)
    test_info(t)
    test_refusals(t)
    test_wavelengths(t)
    if needs("wavelengths: the readers' checks", "OpenImageIO", "pyopenvdb"):
        test_wavelength_readers(t)
    test_wavelength_refusals(t)
    test_salinity(t)
    return status()


if __name__ == "__main__":
    sys.exit(main())
