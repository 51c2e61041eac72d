"""--resume and the frame lists NAME.ext.frames of animations.

A long animation is interrupted (SIGINT) once some frames are complete;
--resume must keep exactly the frames whose files are intact (their size
and CRC-32, computed here with Python's zlib, match the list, and the
list's job id matches) -- leaving those files untouched -- rebuild the rest,
and end with every frame equal to an uninterrupted build's, read back by
OpenImageIO (.exr) and pyopenvdb (.vdb). Damaged files (same size, one byte
changed), an unfinished last line of the list, a changed parameter and a
table in one file (.npy) are each rebuilt; a still refuses --resume.
"""
import glob, os, signal, subprocess, sys, tempfile, time, zlib
import numpy as np

from pycheck import CT, check, needs, status

JOB = ["--size", "192", "--depths", "0.05:0.6:24", "--loop", "2", "--frames", "8", "--threads", "1"]


def build(d, *extra, quiet=True):
    args = [CT, "build", *JOB, "-o", os.path.join(d, "a.vdb"), "-o", os.path.join(d, "a.exr"), *extra]
    if quiet:
        args.append("--quiet")
    return subprocess.run(args, capture_output=True, text=True)


def manifest(d, name="a.exr"):
    """{frame: [(size, crc, file)]} of the complete units of a frame list, verified here."""
    lines = open(os.path.join(d, name + ".frames")).read().split("\n")
    units, files, job = {}, [], lines[0].split()[-1]
    for ln in lines[1:]:
        if ln.startswith("file "):
            _, size, crc, f = ln.split(" ", 3)
            files.append((int(size), int(crc, 16), f))
        elif ln.startswith("end frame "):
            units[int(ln.split()[-1])] = files
            files = []
    return job, units


def intact(d, files):
    for size, crc, f in files:
        data = open(os.path.join(d, f), "rb").read()
        if len(data) != size or (zlib.crc32(data) & 0xFFFFFFFF) != crc:
            return False
    return True


def stamps(d, frame):
    return {p: (os.stat(p).st_ino, os.stat(p).st_mtime_ns) for p in glob.glob(os.path.join(d, "a.%04d.*" % frame))}


def read_exr(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    px = np.asarray(inp.read_image(0, 0, 0, 1, oiio.FLOAT))
    inp.close()
    return px


def read_vdb(path):
    import pyopenvdb as vdb
    g = vdb.read(path, "density")
    arr = np.zeros((192, 192, 24), dtype=np.float32)
    g.copyToArray(arr, ijk=(0, 0, 0))
    return arr


def same_as(ref, d):
    """Largest relative difference between the frames of two directories."""
    worst, count = 0.0, 0
    for f in range(1, 9):
        pairs = [(read_vdb, "a.%04d.vdb" % f)] + [(read_exr, "a.%04d.d%04d.exr" % (f, k)) for k in (0, 11, 23)]
        for reader, name in pairs:
            a, b = reader(os.path.join(ref, name)), reader(os.path.join(d, name))
            diff = float(np.max(np.abs(a.astype(np.float64) - b)) / np.max(np.abs(a)))
            if not np.isfinite(diff):
                print("# %s: not finite" % name)
                return float("inf"), count
            worst = max(worst, diff)
            count += 1
    return worst, count


def interrupt(d):
    """Starts the build, SIGINTs it once frame 3 is complete; returns its result."""
    p = subprocess.Popen([CT, "build", *JOB, "-o", os.path.join(d, "a.vdb"), "-o", os.path.join(d, "a.exr")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not os.path.exists(os.path.join(d, "a.0003.vdb")) and p.poll() is None and time.time() - t0 < 60:
        time.sleep(0.005)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate()
    return p.returncode, err


def test_ranges(ref):
    """Two --frame-range runs side by side (a render farm), then one --resume merges them."""
    with tempfile.TemporaryDirectory() as d:
        outs = ["-o", os.path.join(d, "a.vdb"), "-o", os.path.join(d, "a.exr"), "--quiet"]
        runs = [subprocess.Popen([CT, "build", *JOB, "--frame-range", rng, *outs], stderr=subprocess.PIPE, text=True)
                for rng in ("1:4", "5:8")]
        errs = [p.communicate()[1] for p in runs]
        frames = sorted({int(os.path.basename(p).split(".")[1]) for p in glob.glob(os.path.join(d, "a.0*"))})
        lists = sorted(os.path.basename(p) for p in glob.glob(os.path.join(d, "*.frames*")))
        check(all(p.returncode == 0 for p in runs) and frames == list(range(1, 9)) and
              lists == ["a.exr.frames.0001-0004", "a.exr.frames.0005-0008", "a.vdb.frames.0001-0004",
                        "a.vdb.frames.0005-0008"],
              "--frame-range 1:4 and 5:8 at once: every frame once, one list per range and output", (errs, lists))
        r = subprocess.run([CT, "build", *JOB, "-o", os.path.join(d, "a.vdb"), "-o", os.path.join(d, "a.exr"),
                            "--resume"], capture_output=True, text=True)
        lists = sorted(os.path.basename(p) for p in glob.glob(os.path.join(d, "*.frames*")))
        job, units = manifest(d)
        check(r.returncode == 0 and "resume: 8 of 8 frames complete" in r.stderr and
              lists == ["a.exr.frames", "a.vdb.frames"] and sorted(units) == list(range(1, 9)),
              "--resume over the ranges keeps all 8 and merges their lists into one", (r.stderr, lists))
        worst, _ = same_as(ref, d)
        check(worst <= 1e-6, "the farmed animation equals an uninterrupted build", worst)
        for args, word in ((["--frame-range", "1:9"], "--frame-range: frame range 1:9: LAST is past the frame count 8"),
                           (["--frame-range", "3:2"], "FIRST"),
                           (["--frame-range", "1:2", "-o", os.path.join(d, "t.npy")], "one file")):
            r = subprocess.run([CT, "build", *JOB, *args, "-o", os.path.join(d, "b.vdb")],
                               capture_output=True, text=True)
            check(r.returncode == 2 and word in r.stderr and not glob.glob(os.path.join(d, "b.*")),
                  "--frame-range %s refused (exit 2, says why)" % " ".join(args[1:2]), r.stderr)


def main():
    if not needs("resume: the resumed animation read back", "OpenImageIO", "pyopenvdb"):
        return status()
    with tempfile.TemporaryDirectory() as ref, tempfile.TemporaryDirectory() as d:
        r = build(ref)
        check(r.returncode == 0, "reference animation builds", r.stderr)

        rc, err = interrupt(d)
        job, units = manifest(d)
        left = sorted(os.path.basename(p) for p in glob.glob(os.path.join(d, "*.tmp.*")))
        check(rc == 130 and "--resume" in err, "SIGINT mid-animation: exit 130, the message says --resume continues",
              (rc, err))
        # per output: the EXR slices are encoded on threads of their own, so
        # EXR may commit a frame after the VDB does (each list is its files)
        on_disk = {ext: sorted({int(os.path.basename(p).split(".")[1])
                                for p in glob.glob(os.path.join(d, "a.0*" + ext))}) for ext in (".exr", ".vdb")}
        listed = {ext: sorted(manifest(d, "a" + ext)[1]) for ext in (".exr", ".vdb")}
        check(not left and on_disk == listed and 3 <= len(listed[".vdb"]) < 8 and 2 <= len(listed[".exr"]) < 8,
              "after the interruption: no temporaries; each output's listed frames exactly its frames on disk, "
              "some but not all", (left, listed, on_disk))
        check(all(intact(d, files) for files in units.values()),
              "every listed file has its listed size and CRC-32 (zlib here)")
        kept = sorted(units)
        before = {f: stamps(d, f) for f in kept}

        r = build(d)
        check(r.returncode == 0 and all(stamps(d, f)[p] != before[f][p] for f in kept for p in before[f]),
              "without --resume every frame is built again, the complete ones too", r.stderr)
        for p in glob.glob(os.path.join(d, "*")):
            os.remove(p)
        rc, err = interrupt(d)  # interrupt again, then resume
        job, units = manifest(d)
        kept = sorted(units)
        before = {f: stamps(d, f) for f in kept}
        r = subprocess.run([CT, "build", *JOB, "-o", os.path.join(d, "a.vdb"), "-o", os.path.join(d, "a.exr"),
                            "--resume"], capture_output=True, text=True)
        msg = "resume: %d of 8 frames complete" % len(kept)
        check(r.returncode == 0 and msg in r.stderr, "--resume keeps the %d complete frames and says so" % len(kept),
              r.stderr)
        check(all(stamps(d, f) == before[f] for f in kept), "kept frames are not rewritten (inode and mtime)")
        job2, units = manifest(d)
        check(job2 == job and sorted(units) == list(range(1, 9)) and all(intact(d, u) for u in units.values()),
              "after the resume the list has all 8 frames, intact, same job id")
        worst, count = same_as(ref, d)
        print("# resumed vs uninterrupted build: worst relative difference %.3g over %d images" % (worst, count))
        check(worst <= 1e-6, "the resumed animation equals an uninterrupted build (OpenImageIO, pyopenvdb)", worst)

        # damage: one byte of frame 5's middle depth, same size
        victim = os.path.join(d, "a.0005.d0011.exr")
        data = bytearray(open(victim, "rb").read())
        data[len(data) // 2] ^= 0xFF
        open(victim, "wb").write(bytes(data))
        others = {f: stamps(d, f) for f in (1, 4, 6, 8)}
        r = subprocess.run([CT, "build", *JOB, "-o", os.path.join(d, "a.vdb"), "-o", os.path.join(d, "a.exr"),
                            "--resume"], capture_output=True, text=True)
        check(r.returncode == 0 and "resume: 7 of 8 frames complete" in r.stderr and "a.0005.d0011.exr" in r.stderr
              and "CRC-32" in r.stderr, "a changed byte (same size) fails its CRC-32: that frame alone is rebuilt",
              r.stderr)
        check(all(stamps(d, f) == others[f] for f in others), "the other frames stay untouched")
        worst, _ = same_as(ref, d)
        check(worst <= 1e-6, "the rebuilt frame equals the reference", worst)

        # an unfinished last line (a crash while appending): that unit is rebuilt
        path = os.path.join(d, "a.vdb.frames")
        text = open(path).read()
        open(path, "w").write(text[: text.rindex("end frame 8")] + "end fr")
        r = subprocess.run([CT, "build", *JOB, "-o", os.path.join(d, "a.vdb"), "--resume"],
                           capture_output=True, text=True)
        check(r.returncode == 0 and "resume: 7 of 8 frames complete" in r.stderr,
              "an unfinished last line of the list: only that frame is rebuilt", r.stderr)

        # a unit with its file lines gone claims frame 2 with nothing to check: not kept
        text = open(path).read().split("\n")
        start = text.index("end frame 1") + 1
        end = text.index("end frame 2")
        open(path, "w").write("\n".join(text[:start] + text[end:]))
        r = subprocess.run([CT, "build", *JOB, "-o", os.path.join(d, "a.vdb"), "--resume"],
                           capture_output=True, text=True)
        check(r.returncode == 0 and "resume: 7 of 8 frames complete" in r.stderr,
              "a frame listed without files is rebuilt (nothing to check is not complete)", r.stderr)

        # another job (seed) keeps nothing
        r = subprocess.run([CT, "build", *JOB, "--seed", "7", "-o", os.path.join(d, "a.vdb"), "--resume"],
                           capture_output=True, text=True)
        check(r.returncode == 0 and "resume: 0 of 8 frames" in r.stderr and "another job" in r.stderr,
              "a changed parameter: the list's job id differs, every frame is rebuilt", r.stderr)

        test_ranges(ref)

    with tempfile.TemporaryDirectory() as d:
        small = ["--size", "32", "--depths", "0:0.2:3", "--loop", "1", "--frames", "4"]
        npy = os.path.join(d, "t.npy")
        r1 = subprocess.run([CT, "build", *small, "-o", npy, "--quiet"], capture_output=True, text=True)
        st = os.stat(npy)
        r2 = subprocess.run([CT, "build", *small, "-o", npy, "--resume"], capture_output=True, text=True)
        check(r1.returncode == 0 and r2.returncode == 0 and "4 of 4 frames" in r2.stderr
              and os.stat(npy).st_mtime_ns == st.st_mtime_ns, "a complete .npy animation is kept whole", r2.stderr)
        with open(npy, "r+b") as f:
            f.truncate(st.st_size - 8)
        r3 = subprocess.run([CT, "build", *small, "-o", npy, "--resume"], capture_output=True, text=True)
        check(r3.returncode == 0 and "0 of 4 frames" in r3.stderr and os.stat(npy).st_size == st.st_size,
              "a truncated .npy (one file for all frames) is rebuilt whole", r3.stderr)
        r = subprocess.run([CT, "build", "--size", "32", "--depth", "0.1", "-o", os.path.join(d, "s.npy"), "--resume"],
                           capture_output=True, text=True)
        check(r.returncode == 2 and "--frames" in r.stderr and not os.path.exists(os.path.join(d, "s.npy")),
              "--resume on a still: exit 2, says it needs --frames", r.stderr)
    return status()


if __name__ == "__main__":
    sys.exit(main())
