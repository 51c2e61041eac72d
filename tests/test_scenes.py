"""The POV-Ray scenes, rendered at thumbnail size by POV-Ray itself.

- both scenes parse and render through scripts/render.sh (the same path as
  make render), and vdb_render renders the volume;
- the pool floor under an ocean surface has clearly more contrast than
  under a flat one (the caustics are really on the floor);
- the first frame and the one past the last render the same (the loop);
- another seed gives another image.
Prints PASS/FAIL lines.
"""
import os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, ROOT, check, status


def read(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    px = np.asarray(inp.read_image(0, 0, 0, 3, oiio.FLOAT)).reshape(spec.height, spec.width, 3)
    inp.close()
    return px


def render(out, scenes="pool underwater", **env):
    e = dict(os.environ, OUT=out, WIDTH="128", HEIGHT="72", FRAMES="4", SCENES=scenes, **env)
    return subprocess.run(["bash", os.path.join(ROOT, "scripts", "render.sh")], cwd=ROOT, env=e,
                          capture_output=True, text=True)


def floor_contrast(png):
    px = read(png).mean(axis=2)
    h, w = px.shape
    region = px[h // 2:, w // 4: 3 * w // 4]  # the floor seen through the water
    return region.std() / region.mean()


def main():
    t = tempfile.mkdtemp()
    r = render(t + "/a")
    ok = r.returncode == 0 and all(read(t + "/a/%s.png" % s).max() > 0.05 for s in ("pool", "underwater"))
    check(ok, "pool.pov and underwater.pov parse and render with POV-Ray", r.stdout + r.stderr)
    ok = os.path.exists(t + "/a/vdb_render.png") and read(t + "/a/vdb_render.png").max() > 0.01
    check(ok, "vdb_render renders the VDB volume", r.stdout + r.stderr)

    r2 = render(t + "/flat", "pool", EXTRA="--surface sine --amplitude 0")
    c_ocean, c_flat = floor_contrast(t + "/a/pool.png"), floor_contrast(t + "/flat/pool.png")
    print("# floor contrast (std/mean): ocean %.3f, flat %.3f" % (c_ocean, c_flat))
    check(r2.returncode == 0 and c_ocean > 2 * c_flat, "caustics: ocean floor has > 2x the contrast of a flat one",
          "ocean %.3f flat %.3f %s" % (c_ocean, c_flat, r2.stderr))

    pov = ["povray", "-D", "+I" + os.path.join(ROOT, "scenes", "pool.pov"), "+W96", "+H54", "-GA",
           "+L" + t + "/a/tables", "+L" + os.path.join(ROOT, "scenes")]
    a = subprocess.run(pov + ["+K0", "+O" + t + "/k0.png"], capture_output=True, text=True)
    b = subprocess.run(pov + ["+K1", "+O" + t + "/k1.png"], capture_output=True, text=True)
    c = subprocess.run(pov + ["+K0.25", "+O" + t + "/k25.png"], capture_output=True, text=True)
    ok = a.returncode == b.returncode == c.returncode == 0
    same = ok and np.array_equal(read(t + "/k0.png"), read(t + "/k1.png"))
    moved = ok and not np.array_equal(read(t + "/k0.png"), read(t + "/k25.png"))
    check(same and moved, "loop: clock 0 and clock 1 render the same, clock 0.25 differs", a.stderr[-300:])

    r3 = render(t + "/s2", "pool", SEED="2")
    d = np.abs(read(t + "/s2/pool.png") - read(t + "/a/pool.png")).mean() if r3.returncode == 0 else 0
    check(d > 0.01, "another seed, another image", "mean |difference| %.4f %s" % (d, r3.stderr))
    return status()


if __name__ == "__main__":
    sys.exit(main())
