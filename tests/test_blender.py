"""Blender (Debian's 3.4, headless Cycles) reads caustab's .vdb as a volume
through scenes/blender/caustab_volume.py, and what it renders is the table:

- Blender finds the grid "density" with caustab's voxel size (dx, dx, dz);
- values and orientation: an orthographic view straight down through one
  tile, emission = density and nothing else, shows at each pixel the depth
  integral of the table (NumPy, from the .npy of the same build), after
  Cycles' cubic B-spline interpolation (weights 1/6, 2/3, 1/6 at the voxel
  centres, which Blender places at (i + 1/2) x voxel size): to 1%, with the
  x and y axes as caustab's (a transposed or flipped table would not match);
- the depth axis: emission = density x the grid's own z shows the
  density-weighted mean depth of the table at each pixel: it matches the
  table's depths going down (z = depth), not the reverse;
- a small Cycles render of the scene (volume, water, floor slice) is not
  blank and changes when the table does (another seed).
Prints PASS/FAIL lines.
"""
import json, os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, ROOT, check, needs, status

SCRIPT = os.path.join(ROOT, "scenes", "blender", "caustab_volume.py")


def read(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    px = np.asarray(inp.read_image(0, 0, 0, 3, oiio.FLOAT)).reshape(spec.height, spec.width, 3).astype(float)
    inp.close()
    return px


def blender(*args):
    return subprocess.run(["blender", "-b", "--factory-startup", "-P", SCRIPT, "--"] + list(args),
                          capture_output=True, text=True)


def bspline(a):
    """Cycles' cubic B-spline at the voxel centres, periodic (neighbouring tiles)."""
    for ax in (0, 1):
        a = (np.roll(a, 1, ax) + 4 * a + np.roll(a, -1, ax)) / 6
    return a


def test_z_up(t, n, depths, integral, mean_depth, inner):
    """The same table written z-up (--vdb-up z) is placed as it is: the same depth integral and the same mean
    depth of the light as the default +z-down file, which the script mirrors."""
    r = subprocess.run([CT, "build", "--quiet", "--preset", "sea", "--size", "256", "--out-size", str(n),
                        "--depths", "0:2:%d" % depths, "--sun-elevation", "55", "--sun-azimuth", "40",
                        "--vdb-up", "z", "-o", t + "/tz.vdb"], capture_output=True, text=True)
    a = blender("--vdb", t + "/tz.vdb", "-o", t + "/integral_z.exr", "--width", str(n), "--height", str(n),
                "--samples", "64", "--probe", "integral")
    b = blender("--vdb", t + "/tz.vdb", "-o", t + "/depth_z.exr", "--width", str(n), "--height", str(n),
                "--samples", "64", "--probe", "depth")
    if r.returncode or a.returncode or b.returncode:
        check(False, "blender: a --vdb-up z table renders", (r.stderr + a.stderr + b.stderr)[-300:])
        return
    got = read(t + "/integral_z.exr")[:, :, 0]
    depth = read(t + "/depth_z.exr")[:, :, 0] / got
    e_int, e_depth = np.abs(got / integral - 1)[inner].max(), np.abs(depth - mean_depth)[inner].max()
    print("# --vdb-up z in Blender vs the +z-down file: depth integral %.2e relative, mean depth %.2e m" % (e_int, e_depth))
    check("z up (--vdb-up z)" in a.stdout and e_int < 1e-3 and e_depth < 1e-3,
          "blender: a --vdb-up z table (z-up already) gives the same volume as the default file", (e_int, e_depth))


def main():
    if not needs("blender: the volume in Cycles", "blender", "OpenImageIO"):
        return status()
    t = tempfile.mkdtemp()
    n, depths = 64, 33
    r = subprocess.run([CT, "build", "--quiet", "--preset", "sea", "--size", "256", "--out-size", str(n),
                        "--depths", "0:2:%d" % depths, "--sun-elevation", "55", "--sun-azimuth", "40",
                        "-o", t + "/t.vdb", "-o", t + "/t.npy"], capture_output=True, text=True)
    if r.returncode:
        check(False, "blender: the table builds", r.stderr)
        return status()
    table = np.load(t + "/t.npy").astype(float)  # [depth][y][x]
    meta = json.load(open(t + "/t.json"))
    dx = meta["tile"] / n if "tile" in meta else 8.0 / n
    dz = 2.0 / (depths - 1)

    a = blender("--vdb", t + "/t.vdb", "-o", t + "/integral.exr", "--width", str(n), "--height", str(n),
                "--samples", "64", "--probe", "integral")
    line = [l for l in a.stdout.splitlines() if l.startswith("caustab_volume: ") and "grid density" in l]
    ok = a.returncode == 0 and line and ("voxel %.5g x %.5g x %.5g m" % (dx, dx, dz)) in line[0]
    check(ok, "blender: reads the grid density with caustab's voxel size (dx, dx, dz)",
          (line or [a.stdout[-300:] + a.stderr[-300:]])[0])
    if a.returncode:
        return status()
    got = read(t + "/integral.exr")[:, :, 0]
    want = bspline(table.sum(axis=0) * dz)
    inner = (slice(2, -2), slice(2, -2))
    err = np.abs(got / want - 1)[inner].max()
    others = {"transposed": np.abs(got / want.T - 1)[inner].max(), "flipped in y": np.abs(got / want[::-1] - 1)[inner].max()}
    print("# Blender's depth integral vs the table's (B-spline filtered): max relative difference %.2e "
          "(transposed %.2f, flipped %.2f)" % (err, others["transposed"], others["flipped in y"]))
    check(err < 0.01 and min(others.values()) > 0.05,
          "blender: values and x, y orientation equal the .npy (depth integral through one tile, to 1%)", err)

    b = blender("--vdb", t + "/t.vdb", "-o", t + "/depth.exr", "--width", str(n), "--height", str(n),
                "--samples", "64", "--probe", "depth")
    if b.returncode == 0:
        mean_depth = read(t + "/depth.exr")[:, :, 0] / got
        z = np.arange(depths) * dz  # the table's depths: the script moves Blender's voxel centres back onto them
        down = bspline(np.tensordot(z, table, 1) * dz) / want
        up = bspline(np.tensordot(z[::-1], table, 1) * dz) / want
        e_down, e_up = np.abs(mean_depth - down)[inner].max(), np.abs(mean_depth - up)[inner].max()
        print("# mean depth of the light: Blender vs the table going down %.2e m, vs reversed %.3f m" % (e_down, e_up))
        check(e_down < 0.01 and e_up > 0.05, "blender: the depth axis points down the table (z = depth, mirrored "
              "into Blender's z-up world), each plane at its own depth", (e_down, e_up))
        test_z_up(t, n, depths, got, mean_depth, inner)
    else:
        check(False, "blender: the depth probe renders", b.stderr[-300:])

    imgs = {}
    for tag, seed in (("a", "1"), ("again", "1"), ("b", "2")):
        out = "%s/scene_%s.exr" % (t, tag)
        vdb = "%s/s%s.vdb" % (t, seed)
        r = subprocess.run([CT, "build", "--quiet", "--preset", "sea", "--size", "256", "--out-size", "64",
                            "--seed", seed, "--depths", "0:3:13", "-o", vdb], capture_output=True, text=True)
        c = blender("--vdb", vdb, "-o", out, "--width", "96", "--height", "54", "--samples", "4", "--tiles", "3",
                    "--tile", "8")
        imgs[tag] = read(out) if r.returncode == 0 and c.returncode == 0 else None
    ok = all(i is not None for i in imgs.values())
    same = np.abs(imgs["a"] - imgs["again"]).mean() if ok else 1
    other = np.abs(imgs["a"] - imgs["b"]).mean() if ok else 0
    print("# Cycles scene 96x54 (linear): mean %.3f, std %.3f; the same table again differs by %.2e, another seed "
          "by %.2e on average" % ((imgs["a"].mean(), imgs["a"].std(), same, other) if ok else (0, 0, same, other)))
    check(ok and imgs["a"].mean() > 0.02 and imgs["a"].std() > 0.01 and other > 1e-4 * imgs["a"].mean()
          and other > 10 * same, "blender: a small Cycles render of the scene is not blank and changes with the table "
          "(and only with it)", (same, other))
    return status()


if __name__ == "__main__":
    sys.exit(main())
