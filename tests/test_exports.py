"""Every output format read back by an independent reader.

  .exr  OpenImageIO (python3-openimageio) and exrheader
  .vdb  OpenVDB's Python module (pyopenvdb), vdb_print, vdb_render
  .df3  POV-Ray itself parses and renders a scene that reads it; the bytes
        are also decoded here from the format's definition
  .png  OpenImageIO
Values must equal the .npy of the same run (float exactly; HALF within
1e-3 relative; df3 within its quantization step). Prints PASS/FAIL lines.
"""
import glob, json, os, re, shutil, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, ROOT, check, needs, status


def run(*args):
    return subprocess.run([CT, "build", "--quiet", *args], capture_output=True, text=True)


def build(*args):
    r = run(*args)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)


def read_oiio(path, subimage=0):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(oiio.geterror())
    inp.seek_subimage(subimage, 0)
    spec = inp.spec()
    pix = inp.read_image(subimage, 0, 0, spec.nchannels, oiio.FLOAT)
    inp.close()
    return spec, np.asarray(pix).reshape(spec.height, spec.width, spec.nchannels)


def test_vdb(t, table, depths):
    import pyopenvdb as vdb
    grids, meta = vdb.readAll(os.path.join(t, "a.vdb"))
    g = grids[0]
    check(g.name == "density" and g.gridClass == vdb.GridClass.FOG_VOLUME and len(grids) == 1,
          "VDB: one FloatGrid 'density', fog volume", (g.name, g.gridClass))
    dz = (depths[-1] - depths[0]) / (len(depths) - 1)
    vs = g.transform.voxelSize()
    check(abs(vs[0] - 1 / 64) < 1e-12 and abs(vs[2] - dz) < 1e-12, "VDB voxel size (dx, dx, dz)", vs)
    world = g.transform.indexToWorld((3, 5, 2))
    check(abs(world[2] - depths[2]) < 1e-12 and abs(world[0] - 3 / 64) < 1e-12,
          "VDB index (i, j, k) -> world (x, y, depth)", world)
    arr = np.zeros((64, 64, len(depths)), dtype=np.float32)  # [x][y][z] from copyToArray
    g.copyToArray(arr, ijk=(0, 0, 0))
    check(np.array_equal(np.transpose(arr, (2, 1, 0)), table), "VDB values equal the npy exactly (pyopenvdb)")
    m = g.metadata
    check(abs(m["wavelength"] - json.load(open(os.path.join(t, "a.json")))["wavelength"]) < 1e-15
          and m["surface"] == "ocean" and m["seed"] == 1 and "caustab" in m["program"] and m["depth_count"] == 4,
          "VDB metadata: wavelength, surface, seed, version", m)
    p = subprocess.run(["vdb_print", "-l", "-m", os.path.join(t, "a.vdb")], capture_output=True, text=True).stdout
    check("blosc" in p and "fog volume" in p, "vdb_print: Blosc compression, fog volume", p[:200])
    # vdb_render traces only cubic voxels: a table with dz = dx
    cube = os.path.join(t, "cube.vdb")
    build("--size", "64", "--depths", "0.1:%r:32" % (0.1 + 31 / 64), "-o", cube)
    img = os.path.join(t, "render.exr")
    r = subprocess.run(["vdb_render", cube, img, "-res", "96x64", "-cpus", "1"], capture_output=True, text=True)
    ok = r.returncode == 0 and os.path.exists(img)
    if ok:
        _, px = read_oiio(img)
        ok = px[:, :, :3].max() > 0.01
    check(ok, "vdb_render renders the table to a non-empty image", r.stderr)
    test_vdb_tolerance_and_up(t, vdb)
    test_vdb_many_leaves(t, vdb)


def test_vdb_many_leaves(t, vdb):
    """A table of more leaves than the writer compresses at once (2048), with
    partial leaves at every edge, and a colour grid: values and active voxels
    read back by pyopenvdb equal the .npy exactly, the grids' leaf counts the
    table's 8^3 blocks."""
    npy, out = os.path.join(t, "big.npy"), os.path.join(t, "big.vdb")
    build("--size", "300", "--depths", "0.1:1.5:21", "--channels", "rgb", "-o", npy, "-o", out)
    table = np.load(npy)  # [depth][y][x][rgb]
    grids, _ = vdb.readAll(out)
    by = {g.name: g for g in grids}
    blocks = 38 * 38 * 3  # ceil(300 / 8)^2 x ceil(21 / 8)
    check(by["density"].leafCount() == blocks and by["Cd"].leafCount() == blocks and blocks > 2048,
          "VDB of %d leaves in each grid (more than a batch of 2048)" % blocks,
          (by["density"].leafCount(), by["Cd"].leafCount()))
    cd = np.zeros((300, 300, 21, 3), dtype=np.float32)
    by["Cd"].copyToArray(cd, ijk=(0, 0, 0))
    lum = np.zeros((300, 300, 21), dtype=np.float32)
    by["density"].copyToArray(lum, ijk=(0, 0, 0))
    want = (0.2126 * table[..., 0].astype(np.float64) + 0.7152 * table[..., 1] + 0.0722 * table[..., 2])
    check(np.array_equal(np.transpose(cd, (2, 1, 0, 3)), table)
          and np.abs(np.transpose(lum, (2, 1, 0)) - want).max() < 1e-5 * want.max()
          and by["density"].activeVoxelCount() == np.count_nonzero(want != 0),
          "many-leaf VDB: Cd equals the npy exactly, density its luminance, every nonzero voxel active (pyopenvdb)")
    # z up: index k holds depth 20 - k, so the 8 depths of each flush straddle leaves (13..20, 5..12, 0..4)
    up = os.path.join(t, "big_up.vdb")
    build("--size", "300", "--depths", "0.1:1.5:21", "--channels", "rgb", "--vdb-up", "z", "-o", up)
    cd_up = np.zeros((300, 300, 21, 3), dtype=np.float32)
    vdb.read(up, "Cd").copyToArray(cd_up, ijk=(0, 0, 0))
    check(np.array_equal(np.transpose(cd_up, (2, 1, 0, 3))[::-1], table),
          "many-leaf VDB, z up (depth planes straddling leaves): Cd equals the npy reversed in depth, exactly")


def test_vdb_tolerance_and_up(t, vdb):
    """--vdb-tolerance T: exactly the voxels above T are active, with their values; --vdb-up z: world z = -depth."""
    npy, pruned = os.path.join(t, "tol.npy"), os.path.join(t, "tol.vdb")
    build("--size", "64", "--depths", "0.1:1.5:8", "-o", npy, "-o", pruned, "--vdb-tolerance", "0.5",
          "--vdb-up", "z")
    table = np.load(npy)
    g = vdb.read(pruned, "density")
    arr = np.zeros((64, 64, 8), dtype=np.float32)
    g.copyToArray(arr, ijk=(0, 0, 0))
    got = np.transpose(arr, (2, 1, 0))[::-1]  # z up: index k holds depth 7 - k
    want = np.where(table > 0.5, table, 0)
    check(g.activeVoxelCount() == int((table > 0.5).sum()) and np.array_equal(got, want),
          "--vdb-tolerance 0.5: the %d voxels above it active with their values, the rest 0 (error <= 0.5)"
          % int((table > 0.5).sum()), (g.activeVoxelCount(), int((table > 0.5).sum())))
    world = g.transform.indexToWorld((3, 5, 2))
    z = np.linspace(0.1, 1.5, 8)
    check(abs(world[2] + z[5]) < 1e-12 and abs(world[0] - 3 / 64) < 1e-12 and "+z up" in g.metadata["depth_axis"]
          and g.transform.voxelSize()[2] > 0,
          "--vdb-up z: index (i, j, k) -> world (x, y, -depth of plane 7 - k): z up, no reflection (positive voxel "
          "size), said in the metadata", world)


def test_df3(t, table, depths):
    raw = open(os.path.join(t, "v.df3"), "rb").read()
    nx, ny, nz = np.frombuffer(raw[:6], dtype=">u2")
    vox = np.frombuffer(raw[6:], dtype=">u2").reshape(nz, ny, nx).astype(float) / 65535
    inc = open(os.path.join(t, "v.inc")).read()
    scale = float(re.search(r"v_Scale = ([0-9.e+-]+);", inc).group(1))
    err = np.abs(vox * scale - table).max()
    check((nx, ny, nz) == (64, 64, len(depths)) and err <= scale / 65535 * 0.51,
          "df3 voxels equal the npy within one 16-bit step", "dims %s err %.3g step %.3g" % ((nx, ny, nz), err, scale / 65535))
    check(abs(scale - table.max()) <= 1e-6 * scale, "df3 include declares the scale (max intensity)", scale)
    scene = os.path.join(t, "df3.pov")
    open(scene, "w").write('''#version 3.7;
#include "v.inc"
global_settings { assumed_gamma 1 }
camera { orthographic location <0.5, 0.5, -2> look_at <0.5, 0.5, 0> right x up y }
box { 0, 1 hollow pigment { rgbt 1 }
  interior { media { emission 2 density { density_file df3 v_File(0) interpolate 1 } } }
  scale v_Max - v_Min translate v_Min }
background { rgb 0 }
''')
    r = subprocess.run(["povray", "-D", "+I" + scene, "+O" + os.path.join(t, "df3.png"), "+W48", "+H48", "-GA"],
                       cwd=t, capture_output=True, text=True)
    ok = r.returncode == 0 and os.path.exists(os.path.join(t, "df3.png"))
    if ok:
        _, px = read_oiio(os.path.join(t, "df3.png"))
        ok = px.max() > 0.05 and px.std() > 0.001
    check(ok, "POV-Ray parses and renders a scene reading the df3", r.stderr[-400:])
    build("--size", "64", "--depths", "0.1:0.6:3", "--df3-bits", "8", "-o", os.path.join(t, "b8.df3"))
    check(os.path.getsize(os.path.join(t, "b8.df3")) == 6 + 64 * 64 * 3, "df3 8-bit: one byte per voxel")


def test_png(t, table, depths):
    spec, px = read_oiio(os.path.join(t, "a.d0001.png"))
    s = np.sort(table[1].ravel())
    white = s[int(np.floor(99.5 / 100 * (s.size - 1) + 0.5))]
    want = np.clip(table[1] / white, 0, 1)
    gamma = spec.get_float_attribute("oiio:Gamma", 0)
    check(spec.format == "uint16" and spec.nchannels == 1, "PNG: 16-bit grayscale", spec.format)
    check(abs(gamma - 1.0) < 1e-6, "PNG: gAMA 1.0 (linear)", gamma)
    check(np.abs(px[:, :, 0] - want).max() <= 1.01 / 65535, "PNG values are I / P99.5, clipped",
          np.abs(px[:, :, 0] - want).max())
    sheet, sp = read_oiio(os.path.join(t, "a.sheet.png"))
    check(sheet.width > 2 * 64 and sheet.height > 2 * 64 and sp.max() > 0.5 and not os.path.exists(os.path.join(t, "a.png")),
          "PNG contact sheet of the depth stack, NAME.sheet.png (no NAME.png a sequence would take)",
          (sheet.width, sheet.height))
    test_png_textures(t)


def test_png_textures(t):
    """One depth: the texture itself as NAME.FFFF.png (a compositor's NAME.####.png), no sheet, no dDDDD;
    --png-bits 8 --png-encoding srgb: 8-bit samples of the sRGB curve, tagged sRGB (OpenImageIO)."""
    d = os.path.join(t, "tex")
    os.makedirs(d)
    build("--size", "48", "--depth", "1", "--loop", "2", "--frames", "3", "-o", os.path.join(d, "floor.png"),
          "-o", os.path.join(d, "floor.npy"))
    names = sorted(f for f in os.listdir(d) if f.endswith(".png"))
    table = np.load(os.path.join(d, "floor.npy"))  # (frames, 1, N, N)
    s = np.sort(table[0, 0].ravel())
    white = s[int(np.floor(99.5 / 100 * (s.size - 1) + 0.5))]  # frame 1's P99.5, computed here
    err = max(np.abs(read_oiio(os.path.join(d, "floor.%04d.png" % (f + 1)))[1][:, :, 0]
                     - np.clip(table[f, 0] / white, 0, 1)).max() for f in range(3))
    check(names == ["floor.0001.png", "floor.0002.png", "floor.0003.png"] and err <= 1.01 / 65535,
          "one depth: NAME.FFFF.png is the frame's texture, every frame I / (frame 1's P99.5): one exposure", (names, err))
    own = [np.sort(table[f, 0].ravel())[int(np.floor(99.5 / 100 * (48 * 48 - 1) + 0.5))] for f in range(3)]
    check(max(own) / min(own) > 1.001, "(the frames' own percentiles differ, so a per-frame exposure would flicker)", own)
    build("--size", "48", "--depth", "1", "--loop", "2", "--frames", "3", "--frame-range", "2:3",
          "-o", os.path.join(d, "part.png"))
    same = all(open(os.path.join(d, "floor.%04d.png" % f), "rb").read() == open(os.path.join(d, "part.%04d.png" % f), "rb").read()
               for f in (2, 3))
    check(same and not os.path.exists(os.path.join(d, "part.0001.png")),
          "--frame-range 2:3 writes the same bytes as the whole run (the exposure is still frame 1's)")
    build("--size", "48", "--depth", "1", "--loop", "2", "--frames", "3", "--png-white", "2.5",
          "-o", os.path.join(d, "fixed.png"))
    err = max(np.abs(read_oiio(os.path.join(d, "fixed.%04d.png" % (f + 1)))[1][:, :, 0]
                     - np.clip(table[f, 0] / 2.5, 0, 1)).max() for f in range(3))
    check(err <= 1.01 / 65535, "--png-white 2.5: every frame I / 2.5", err)
    build("--size", "32", "--depths", "0.2:0.6:3", "--loop", "1", "--frames", "2", "-o", os.path.join(d, "deep.png"))
    build("--size", "32", "--depths", "0.2:0.6:3", "--loop", "1", "--frames", "2", "--png-sheet", "yes",
          "-o", os.path.join(d, "asked.png"))
    deep = sorted(f for f in os.listdir(d) if f.startswith("deep.") and f.endswith(".png"))
    asked = sorted(f for f in os.listdir(d) if f.startswith("asked.sheet."))
    check(deep == ["deep.%04d.d%04d.png" % (f, k) for f in (1, 2) for k in range(3)]
          and asked == ["asked.sheet.0001.png", "asked.sheet.0002.png"],
          "an animation of several depths: NAME.FFFF.dDDDD.png, its contact sheets only with --png-sheet yes",
          (deep, asked))
    r = run("--size", "48", "--depth", "1", "--png-white", "2", "-o", os.path.join(d, "x.npy"))
    check(r.returncode == 2 and "--png-white" in r.stderr and ".png" in r.stderr,
          "a PNG option without a PNG output is refused, naming it", r.stderr.strip())
    build("--size", "48", "--depth", "1", "--png-bits", "8", "--png-encoding", "srgb", "-o", os.path.join(d, "s.png"),
          "-o", os.path.join(d, "s.npy"))
    spec, px = read_oiio(os.path.join(d, "s.png"))
    lin = np.clip(np.load(os.path.join(d, "s.npy"))[0] / np.sort(np.load(os.path.join(d, "s.npy"))[0].ravel())[
        int(np.floor(99.5 / 100 * (48 * 48 - 1) + 0.5))], 0, 1)
    lin = np.round(lin * 65535) / 65535  # the 16-bit linear step the writer takes first
    srgb = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * lin ** (1 / 2.4) - 0.055)
    check(spec.format == "uint8" and spec.get_string_attribute("oiio:ColorSpace") == "sRGB"
          and np.abs(px[:, :, 0] - srgb).max() <= 0.51 / 255,
          "--png-bits 8 --png-encoding srgb: 8-bit sRGB samples, tagged sRGB", (spec.format,
          spec.get_string_attribute("oiio:ColorSpace"), float(np.abs(px[:, :, 0] - srgb).max()) * 255))


def test_sequences_and_failures(t):
    build("--size", "32", "--depths", "0.1:0.3:2", "--loop", "1", "--frames", "3",
          "-o", os.path.join(t, "s.vdb"), "-o", os.path.join(t, "s.exr"), "-o", os.path.join(t, "w.df3"))
    names = sorted(os.path.basename(p) for p in glob.glob(os.path.join(t, "[sw].*")))
    want = ["s.0001.d0000.exr", "s.0001.d0001.exr", "s.0001.vdb", "s.0002.d0000.exr", "s.0002.d0001.exr",
            "s.0002.vdb", "s.0003.d0000.exr", "s.0003.d0001.exr", "s.0003.vdb", "s.exr.frames", "s.inc",
            "s.vdb.frames", "w.0001.df3", "w.0002.df3", "w.0003.df3", "w.df3.frames", "w.inc"]
    check(names == want, "animations: numbered sequences name.0001.vdb ... and the frame lists NAME.ext.frames",
          names)
    r = run("--size", "32", "--depth", "0.1", "-o", os.path.join(t, "c.exr"), "-o", os.path.join(t, "c.df3"))
    check(r.returncode == 2 and "NAME.inc" in r.stderr and not glob.glob(os.path.join(t, "c.*")),
          "NAME.exr and NAME.df3 together are refused (both write NAME.inc)", r.stderr)
    d = os.path.join(t, "fail")
    os.mkdir(d)
    r = run("--size", "32", "--depths", "0.1,0.2,0.5", "-o", os.path.join(d, "x.npy"), "-o", os.path.join(d, "x.vdb"))
    check(r.returncode == 2 and "uniformly spaced" in r.stderr and os.listdir(d) == [],
          "VDB refuses non-uniform depths, nothing written", (r.returncode, r.stderr, os.listdir(d)))
    r = run("--size", "32", "--depths", "0.1:0.2:2", "-o", os.path.join(d, "x.npy"), "-o", os.path.join(d, "no/x.exr"))
    check(r.returncode == 1 and "no/x.d0000.exr" in r.stderr and os.listdir(d) == [],
          "a failing writer leaves no other output behind", (r.returncode, r.stderr, os.listdir(d)))
    # a failure at the finish (the PNG contact sheet over a 100 kB file-size
    # limit; every slice is under it) while the EXR's finish commits beside it
    import resource, signal

    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (100000, 100000))
    r = subprocess.run([CT, "build", "--quiet", "--size", "64", "--depths", "0.1:1:64", "-o", os.path.join(d, "a.exr"),
                        "-o", os.path.join(d, "b.png")], capture_output=True, text=True, preexec_fn=small_files,
                       env=dict(os.environ, CAUSTAB_WISDOM=""))
    check(r.returncode == 1 and "b.sheet.png: write failed" in r.stderr and os.listdir(d) == [],
          "an output failing at the finish leaves no other output behind (none is renamed into place)",
          (r.returncode, r.stderr, os.listdir(d)[:4]))


def test_exr(t, table, table3, depths):
    spec, px = read_oiio(os.path.join(t, "a.d0002.exr"))
    attrs = {a.name: a.value for a in spec.extra_attribs}
    check(spec.channelnames == ("Y",) and spec.format == "float", "EXR: one FLOAT channel Y", spec.channelnames)
    same = all(np.array_equal(read_oiio(os.path.join(t, "a.d%04d.exr" % d))[1][:, :, 0], table[d])
               for d in range(len(depths)))
    check(same, "EXR FLOAT slices equal the npy exactly (OpenImageIO)")
    check(abs(attrs.get("depth", -1) - depths[2]) < 1e-12 and abs(attrs.get("dx", 0) - 1 / 64) < 1e-15,
          "EXR attributes depth and dx", attrs)
    hdr = subprocess.run(["exrheader", os.path.join(t, "a.d0000.exr")], capture_output=True, text=True).stdout
    check("compression (type compression): none" in hdr and "wavelength (type double)" in hdr
          and "ior (type double)" in hdr, "exrheader: FLOAT uncompressed by default, wavelength and ior", hdr[:300])
    build("--size", "64", "--depths", "0.1:0.6:3", "--exr-half", "-o", os.path.join(t, "h.exr"))
    spec, px = read_oiio(os.path.join(t, "h.d0001.exr"))
    err = np.abs(px[:, :, 0] - table3[1]).max() / np.abs(table3[1]).max()
    check(spec.format == "half" and err < 1e-3, "EXR HALF within 1e-3 relative", "%s %.3g" % (spec.format, err))
    hdr = subprocess.run(["exrheader", os.path.join(t, "h.d0001.exr")], capture_output=True, text=True).stdout
    check("compression (type compression): zip" in hdr, "exrheader: HALF ZIP-compressed by default", hdr[:300])
    for codec in ("zip", "piz", "none"):
        build("--size", "64", "--depths", "0.1:0.6:3", "--exr-compression", codec, "-o", os.path.join(t, codec + ".exr"))
        hdr = subprocess.run(["exrheader", os.path.join(t, codec + ".d0002.exr")], capture_output=True, text=True).stdout
        same = all(np.array_equal(read_oiio(os.path.join(t, "%s.d%04d.exr" % (codec, d)))[1][:, :, 0], table3[d])
                   for d in range(3))
        check(same and "compression (type compression): " + codec in hdr,
              "EXR --exr-compression %s: exrheader names it, OpenImageIO reads the table exactly" % codec, hdr[:200])
    build("--size", "64", "--depths", "0.1:0.6:3", "--exr-multipart", "-o", os.path.join(t, "m.exr"))
    same = all(np.array_equal(read_oiio(os.path.join(t, "m.exr"), d)[1][:, :, 0], table3[d]) for d in range(3))
    check(same and not glob.glob(os.path.join(t, "m.d*.exr")), "EXR multi-part: one part per depth, equal values")


def chunk_sizes(path):
    """Stored byte counts of the chunks of a single-part scanline EXR, from the file layout."""
    import struct
    data = open(path, "rb").read()
    p = 8
    while data[p] != 0:  # attributes: name, type, size, value; a 0 byte ends the header
        name_end = data.index(b"\0", p)
        type_end = data.index(b"\0", name_end + 1)
        p = type_end + 5 + struct.unpack("<i", data[type_end + 1:type_end + 5])[0]
    p += 1
    at = data.index(b"dataWindow\0box2i\0") + 21  # then the size (16) and xmin, ymin, xmax, ymax
    ymin, ymax = struct.unpack("<i", data[at + 4:at + 8])[0], struct.unpack("<i", data[at + 12:at + 16])[0]
    count = (ymax - ymin + 16) // 16
    return [struct.unpack("<i", data[o + 4:o + 8])[0] for o in struct.unpack("<%dQ" % count, data[p:p + 8 * count])]


def test_exr_incompressible(t):
    """Chunks that ZIP cannot shrink (OpenEXR 3.1 corrupts those it shrinks to exactly the raw size)."""
    build("--size", "192", "--depths", "0.05:0.6:24", "--exr-compression", "zip", "-o", os.path.join(t, "z.exr"),
          "-o", os.path.join(t, "z.npy"))
    table = np.load(os.path.join(t, "z.npy"))
    raw = sum(s == 16 * 192 * 4 for d in range(24) for s in chunk_sizes(os.path.join(t, "z.d%04d.exr" % d)))
    bad = [d for d in range(24) if not np.array_equal(read_oiio(os.path.join(t, "z.d%04d.exr" % d))[1][:, :, 0],
                                                      table[d])]
    print("# 192^2 x 24 EXR slices: %d of %d chunks stored raw (ZIP does not shrink them)" % (raw, 24 * 12))
    check(raw > 0 and not bad, "EXR chunks stored raw read back exactly (OpenImageIO)", (raw, bad))


def test_info(t, table):
    """caustab info reads each format back: dims and value range."""
    for name, dims in (("a.npy", "4 x 64 x 64"), ("a.vdb", "64 x 64 x 4"), ("a.d0002.exr", "1 x 64 x 64"),
                       ("v.df3", "4 x 64 x 64")):
        r = subprocess.run([CT, "info", os.path.join(t, name)], capture_output=True, text=True)
        m = re.search(r"values min ([0-9.e+-]+), max ([0-9.e+-]+)", r.stdout)
        want = table[2] if name.endswith(".exr") else table
        lo, hi = (want.min() / want.max(), 1.0) if name.endswith(".df3") else (want.min(), want.max())
        ok = r.returncode == 0 and dims in r.stdout and m and abs(float(m.group(1)) - lo) <= 1e-4 * hi \
            and abs(float(m.group(2)) - hi) <= 1e-5 * hi
        check(ok, "caustab info %s: dims and value range" % name, r.stdout[:300] + r.stderr)
    # the build's spacing: a 1 m tile at 64 samples, depths 0.1:0.7:4 (0.2 m apart)
    for name, want in (("a.npy", (1 / 64, None)), ("v.df3", (1 / 64, 0.2)), ("a.vdb", (1 / 64, 0.2))):
        out = subprocess.run([CT, "info", os.path.join(t, name)], capture_output=True, text=True).stdout
        dx, dz = re.search(r"dx ([0-9.e+-]+) m", out), re.search(r"dz ([0-9.e+-]+) m", out)
        ok = dx and abs(float(dx.group(1)) - want[0]) < 1e-6 and (
            want[1] is None or (dz and abs(float(dz.group(1)) - want[1]) < 1e-6))
        check(ok, "caustab info %s: dx %.6g m%s" % (name, want[0], ", dz %g m" % want[1] if want[1] else ""), out[:200])
    # a PNG slice: its stored samples as OpenImageIO reads them, and what caustab wrote into it
    r = subprocess.run([CT, "info", os.path.join(t, "a.d0001.png")], capture_output=True, text=True)
    _, px = read_oiio(os.path.join(t, "a.d0001.png"))
    m = re.search(r"values min ([0-9.e+-]+), max ([0-9.e+-]+), mean ([0-9.e+-]+)", r.stdout)
    full = re.search(r"caustab.full_scale: ([0-9.e+-]+)", r.stdout)
    depth = re.search(r"caustab.depth_m: ([0-9.e+-]+)", r.stdout)
    unclipped = px[:, :, 0] < 1
    ok = (r.returncode == 0 and "64 x 64 x 1" in r.stdout and "bits: 16" in r.stdout and "gAMA 1 (linear)" in r.stdout
          and m and abs(float(m.group(1)) - px.min()) < 1e-6 and abs(float(m.group(3)) - px.mean()) < 1e-6
          and full and depth and abs(float(depth.group(1)) - 0.3) < 1e-12
          and np.abs(px[:, :, 0][unclipped] * float(full.group(1)) - table[1][unclipped]).max() < 1e-4 * table[1].max())
    check(ok, "caustab info a.d0001.png: its samples (as OpenImageIO reads them), depth, and the full scale that "
          "turns samples back into the table's intensities", r.stdout[:400] + r.stderr)
    r = subprocess.run([CT, "info", os.path.join(t, "a.json")], capture_output=True, text=True)
    check(r.returncode == 2 and "accepted: .npy, .vdb, .exr, .df3, .png" in r.stderr, "caustab info rejects other files",
          r.stderr)


def main():
    t = tempfile.mkdtemp()
    depths = [0.1, 0.3, 0.5, 0.7]
    # a.exr and a.df3 would both write a.inc: the volume is v.df3
    build("--size", "64", "--depths", "0.1:0.7:4", *[a for f in ("a.npy", "a.exr", "a.vdb", "v.df3", "a.png")
                                                     for a in ("-o", os.path.join(t, f))])
    table = np.load(os.path.join(t, "a.npy"))
    build("--size", "64", "--depths", "0.1:0.6:3", "-o", os.path.join(t, "h.npy"))
    table3 = np.load(os.path.join(t, "h.npy"))
    # each group, the readers it runs
    tests = (("exr", ("OpenImageIO", "exrheader"), lambda: test_exr(t, table, table3, depths)),
             ("vdb", ("pyopenvdb", "vdb_print", "vdb_render"), lambda: test_vdb(t, table, depths)),
             ("df3", ("povray",), lambda: test_df3(t, table, depths)),
             ("png", ("OpenImageIO",), lambda: test_png(t, table, depths)),
             ("info", ("OpenImageIO",), lambda: test_info(t, table)),
             ("sequences", (), lambda: test_sequences_and_failures(t)),
             ("exr raw chunks", ("OpenImageIO",), lambda: test_exr_incompressible(t)))
    for name, tools, fn in tests:
        if not needs("exports: the %s checks" % name, *tools):
            continue
        try:
            fn()
        except Exception as e:  # a reader that cannot even open the file is a failure
            check(False, "%s: readers ran" % name, repr(e))
    shutil.rmtree(t)
    return status()


if __name__ == "__main__":
    sys.exit(main())
