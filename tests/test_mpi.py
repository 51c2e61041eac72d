#!/usr/bin/env python3
"""build/caustab-mpi under Open MPI's mpirun against one process.

- An animation with per-frame outputs (.exr, .png, .vdb) built by 1, 2 and
  3 ranks equals the one-process build: EXR, PNG and include files byte for
  byte, VDB voxel for voxel (pyopenvdb; each .vdb carries a random UUID),
  one merged .frames list per output with the same entries, no range lists.
- Builds the ranks cannot share (a still; .npy and .df3, which hold every
  frame in one file) run on rank 0 and equal one process byte for byte.
- A rank that fails (a full disk) stops every rank: exit 1, its message
  names the rank and the reason, no temporary is left.
- SIGTERM to mpirun stops every rank and leaves no temporary; --resume with
  another rank count completes the animation, equal to one process.
"""
import glob
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from pycheck import check, status  # noqa: E402

import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
B = os.environ.get("B", "build")
CT = os.path.join(ROOT, B, "caustab")
CTM = os.path.join(ROOT, B, "caustab-mpi")
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe", "--mca", "btl", "self,vader"]
ANIM = ["build", "--size", "64", "--depths", "0.1:1:4", "--loop", "2", "--frames", "7", "--threads", "1", "--quiet"]


def mpi(n, args, **kw):
    return subprocess.run(MPIRUN + ["-n", str(n), CTM] + args, capture_output=True, text=True, **kw)


def outs(d, names):
    return [x for name in names for x in ("-o", os.path.join(d, name))]


def same_bytes(a, b):
    return open(a, "rb").read() == open(b, "rb").read()


def vdb_equal(a, b):
    import pyopenvdb as vdb
    ga, gb = vdb.read(a, "density"), vdb.read(b, "density")
    x, y = np.zeros((64, 64, 4), np.float32), np.zeros((64, 64, 4), np.float32)
    ga.copyToArray(x), gb.copyToArray(y)
    return np.array_equal(x, y) and ga.activeVoxelCount() == gb.activeVoxelCount() and \
        dict(ga.metadata) == dict(gb.metadata)


def list_entries(path):
    """A .frames list's lines, sorted; a .vdb's CRC left out (each file has its own UUID)."""
    lines = []
    for line in open(path).read().splitlines():
        w = line.split()
        if w[:1] == ["file"] and w[-1].endswith(".vdb"): w[2] = "-"
        lines.append(" ".join(w))
    return sorted(lines)


def compare_dirs(one, other):
    """Names of the files of one that other lacks or holds differently."""
    bad = []
    for f in sorted(os.listdir(one)):
        a, b = os.path.join(one, f), os.path.join(other, f)
        if not os.path.exists(b): bad.append(f + " missing")
        elif f.endswith(".vdb"):
            if not vdb_equal(a, b): bad.append(f)
        elif f.endswith(".frames"):
            if list_entries(a) != list_entries(b): bad.append(f)
        elif not same_bytes(a, b): bad.append(f)
    extra = sorted(set(os.listdir(other)) - set(os.listdir(one)))
    return bad + [e + " extra" for e in extra]


def test_animation(t):
    one = os.path.join(t, "one")
    os.makedirs(one)
    names = ["a.exr", "a.png", "a.vdb"]
    subprocess.run([CT, *ANIM, *outs(one, names)], check=True)
    for n in (1, 2, 3):
        d = os.path.join(t, "r%d" % n)
        os.makedirs(d)
        r = mpi(n, ANIM + outs(d, names))
        bad = compare_dirs(one, d)
        check(r.returncode == 0 and not bad,
              "mpirun -n %d: an animation's .exr, .png, .vdb equal one process's (bytes; VDB voxels), one list each"
              % n, (r.returncode, r.stderr[-300:], bad[:5]))


def test_more_ranks_than_frames(t):
    one, d = os.path.join(t, "few_one"), os.path.join(t, "few")
    os.makedirs(one), os.makedirs(d)
    args = ["build", "--size", "48", "--depths", "0.1:1:3", "--loop", "2", "--frames", "2", "--threads", "1", "--quiet"]
    subprocess.run([CT, *args, "-o", os.path.join(one, "f.exr")], check=True)
    r = mpi(3, args + ["-o", os.path.join(d, "f.exr")])
    bad = compare_dirs(one, d)
    check(r.returncode == 0 and not bad, "mpirun -n 3 for 2 frames (rank 0 builds none): equal to one process",
          (r.returncode, r.stderr[-300:], bad[:5]))


def test_plan_ranks(t):
    import json
    args = ["--size", "256", "--depths", "0.1:1:8", "--loop", "2", "--frames", "7", "--threads", "1"]
    out = os.path.join(t, "pr", "p.exr")
    os.makedirs(os.path.dirname(out))
    plan = json.loads(subprocess.run([CT, "plan", *args, "--ranks", "2", "--json", "-o", out], capture_output=True,
                                     text=True).stdout)
    still = json.loads(subprocess.run([CT, "plan", "--size", "64", "--ranks", "2", "--json", "-o", out],
                                      capture_output=True, text=True).stdout)
    check(plan["frames_per_rank"] == 4 and plan["ranks_split_frames"] and not still["ranks_split_frames"],
          "plan --ranks 2: 7 frames -> 4 a rank at most; a still is not split", (plan, still["ranks_split_frames"]))
    rss = os.path.join(t, "pr", "rss")
    r = subprocess.run(MPIRUN + ["-n", "2", "sh", "-c", 'exec /usr/bin/time -f %%M -o %s.$OMPI_COMM_WORLD_RANK "$@"'
                                 % rss, "sh", CTM, "build", *args, "--quiet", "-o", out], capture_output=True, text=True)
    peaks = [int(open(rss + ".%d" % k).read().split()[-1]) * 1024 for k in (0, 1) if os.path.exists(rss + ".%d" % k)]
    ratio = plan["per_rank_peak_memory_bytes"] / max(peaks) if peaks else 0
    print("# plan --ranks 2: per-rank peak predicted %.1f MiB, measured %s MiB (%.2f)"
          % (plan["per_rank_peak_memory_bytes"] / 2**20, [round(p / 2**20, 1) for p in peaks], ratio))
    check(r.returncode == 0 and len(peaks) == 2 and 0.75 <= ratio <= 1.25,
          "plan --ranks 2: the per-rank peak memory within 25% of each rank's peak RSS", (r.stderr[-300:], ratio))


def test_rank0_alone(t):
    for label, args, names in (("a still", ["build", "--size", "64", "--depths", "0.1:1:4", "--threads", "1",
                                            "--quiet"], ["s.npy", "s.df3", "e.exr"]),
                               ("an animation to .npy and .df3", ANIM, ["b.npy", "b.df3"])):
        one, two = os.path.join(t, "o_" + names[0]), os.path.join(t, "m_" + names[0])
        os.makedirs(one), os.makedirs(two)
        subprocess.run([CT, *args, *outs(one, names)], check=True)
        r = mpi(2, args + outs(two, names))
        bad = compare_dirs(one, two)
        check(r.returncode == 0 and not bad, "mpirun -n 2, %s: rank 0 builds it, equal to one process" % label,
              (r.returncode, r.stderr[-300:], bad[:5]))


def test_failing_rank(t):
    small = os.path.join(t, "small")
    os.makedirs(small)
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=400k", "tmpfs", small]).returncode != 0:
        print("# no tmpfs mount (not root?): the failing-rank check is skipped")
        return
    try:
        r = mpi(2, ["build", "--size", "96", "--depths", "0.1:1:6", "--loop", "2", "--frames", "8", "--threads",
                    "1", "--quiet", "-o", os.path.join(small, "f.exr")])
        left = [f for f in os.listdir(small) if ".tmp" in f]
        check(r.returncode == 1 and "No space left" in r.stderr and "rank" in r.stderr and not left,
              "a rank that fails (full disk) stops every rank: exit 1, its rank and reason named, no temporaries",
              (r.returncode, r.stderr[-400:], left))
    finally:
        subprocess.run(["umount", small])


def test_input_on_one_rank(t):
    """A heightmap that one rank cannot read (another node's file system): no hang."""
    d = os.path.join(t, "hm")
    os.makedirs(d)
    np.save(os.path.join(d, "h.npy"), 0.001 * np.random.default_rng(1).normal(size=(48, 48)))
    wrap = os.path.join(d, "wrap.sh")
    open(wrap, "w").write('#!/bin/sh\nif [ "$OMPI_COMM_WORLD_RANK" = 1 ]; then exec "$@" --heightmap %s/gone.npy; fi\n'
                          'exec "$@" --heightmap %s/h.npy\n' % (d, d))
    os.chmod(wrap, 0o755)
    r = subprocess.run(MPIRUN + ["-n", "2", wrap, CTM, "build", "--depths", "0.1", "--quiet", "-o",
                                 os.path.join(d, "o.npy")], capture_output=True, text=True, timeout=120)
    check(r.returncode == 2 and "rank 1 of 2" in r.stderr and "gone.npy" in r.stderr
          and not glob.glob(os.path.join(d, "o.*")),
          "an input only rank 1 cannot read: every rank exits 2, rank 1's message, nothing written", r.stderr[-300:])


def test_sigterm_resume(t):
    one, d = os.path.join(t, "sig_one"), os.path.join(t, "sig")
    os.makedirs(one), os.makedirs(d)
    args = ["build", "--size", "512", "--depths", "0.1:1:16", "--loop", "2", "--frames", "12", "--threads", "1",
            "--quiet"]
    subprocess.run([CT, *args, *outs(one, ["k.exr", "k.vdb"])], check=True)
    p = subprocess.Popen(MPIRUN + ["-n", "2", CTM] + args + outs(d, ["k.exr", "k.vdb"]),
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while time.time() - t0 < 120 and len(glob.glob(os.path.join(d, "k.0*.vdb"))) < 2 and p.poll() is None:
        time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    err = p.communicate(timeout=120)[1]
    time.sleep(0.5)
    left = [f for f in os.listdir(d) if ".tmp" in f]
    frames = len(glob.glob(os.path.join(d, "k.0*.vdb")))
    check(p.returncode != 0 and not left and frames < 12,
          "SIGTERM to mpirun stops every rank: non-zero exit, no temporaries, %d of 12 frames kept" % frames,
          (p.returncode, err[-300:], left))
    r = mpi(3, args + ["--resume"] + outs(d, ["k.exr", "k.vdb"]))
    bad = compare_dirs(one, d)
    check(r.returncode == 0 and not bad, "--resume with 3 ranks after 2 were stopped: equal to one process",
          (r.returncode, r.stderr[-300:], bad[:5]))


def main():
    if not shutil.which("mpirun") or not os.path.exists(CTM):
        print("# Open MPI or build/caustab-mpi missing (make mpi): the MPI checks are skipped")
        return status()
    t = tempfile.mkdtemp()
    try:
        test_animation(t)
        test_more_ranks_than_frames(t)
        test_plan_ranks(t)
        test_rank0_alone(t)
        test_failing_rank(t)
        test_input_on_one_rank(t)
        test_sigterm_resume(t)
    finally:
        shutil.rmtree(t, ignore_errors=True)
    return status()


if __name__ == "__main__":
    sys.exit(main())
