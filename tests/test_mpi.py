#!/usr/bin/env python3
"""build/caustab-mpi under Open MPI's mpirun against one process.

- An animation with per-frame outputs (.exr, .png, .vdb) built by 1, 2 and
  3 ranks equals the one-process build: EXR, PNG and include files byte for
  byte, VDB voxel for voxel (pyopenvdb; each .vdb carries a random UUID),
  one merged .frames list per output with the same entries, no range lists.
- A .npy is written in place by every rank through MPI-IO: a still split
  over its depths and an animation over its slices (every output .npy),
  or over frames beside per-frame outputs, with 1, 2 and 3 ranks, equal
  one process byte for byte (table, sidecar, .frames list); the summary
  says each rank built only its own block (nothing gathered).
- Fewer frames than ranks (a still, a 2-frame loop on 3 ranks) to .exr,
  .png, .vdb and .npy: the depths are built in blocks and each frame is
  written by the rank that builds its first depth; equal to one process.
- A .df3 (one 0..1 scale over the table: each rank keeps its slices, the
  ranks agree on the peak by a reduction, then each writes its voxels
  through MPI-IO) in every mode, and a .npy with --resume (rank 0 alone),
  equal one process byte for byte.
- A rank that fails (a full disk, for per-frame files and for the shared
  .npy) stops every rank: exit 1, its message names the rank and the
  reason, no temporary is left.
- A rank killed by SIGKILL: --resume with 3 ranks completes the animation,
  equal to one process (the killed rank's temporaries stay: nothing could
  remove them).
- SIGTERM to mpirun stops every rank and leaves no temporary (nor the shared
  .npy's); --resume with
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
from pycheck import check, needs, status  # noqa: E402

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


def test_depth_units(t):
    """Fewer frames than ranks: the slices in blocks, each frame written by the rank holding its first depth."""
    still = ["build", "--size", "64", "--depths", "0.1:1:7", "--threads", "1"]
    short = ["build", "--size", "48", "--depths", "0.1:1:5", "--loop", "2", "--frames", "2", "--threads", "1"]
    for label, args, names, ranks in (("a still", still, ["s.exr", "s.png", "s.vdb", "s.npy"], (2, 3)),
                                      ("2 frames", short, ["f.exr", "f.vdb", "f.npy"], (3,))):
        one = os.path.join(t, "units_one_" + names[0])
        os.makedirs(one)
        subprocess.run([CT, *args, "--quiet", *outs(one, names)], check=True)
        for n in ranks:
            d = os.path.join(t, "units%d_%s" % (n, names[0]))
            os.makedirs(d)
            r = mpi(n, args + outs(d, names), timeout=300)
            bad = compare_dirs(one, d)
            check(r.returncode == 0 and not bad and ("%d ranks built slices" % n) in r.stderr,
                  "mpirun -n %d, %s to .exr, .vdb, .npy...: depths built in blocks, frames written by their first "
                  "depth's rank, equal to one process" % (n, label), (r.returncode, r.stderr[-300:], bad[:5]))


def test_plan_ranks(t):
    import json
    args = ["--size", "256", "--depths", "0.1:1:8", "--loop", "2", "--frames", "7", "--threads", "1"]
    out = os.path.join(t, "pr", "p.exr")
    os.makedirs(os.path.dirname(out))
    plan = json.loads(subprocess.run([CT, "plan", *args, "--ranks", "2", "--json", "-o", out], capture_output=True,
                                     text=True).stdout)
    still = json.loads(subprocess.run([CT, "plan", "--size", "64", "--ranks", "2", "--json", "-o", out],
                                      capture_output=True, text=True).stdout)
    npy = json.loads(subprocess.run([CT, "plan", "--size", "64", "--depths", "0.1:1:9", "--ranks", "2", "--json", "-o",
                                     os.path.join(t, "pr", "p.npy")], capture_output=True, text=True).stdout)
    check(plan["frames_per_rank"] == 4 and plan["ranks_split"] == "frames" and still["ranks_split"] == "units"
          and npy["ranks_split"] == "slices" and npy["slices_per_rank"] == 5,
          "plan --ranks 2: 7 frames -> 4 a rank at most; a still's .exr in depth blocks; a still's 9 .npy depths -> 5",
          (plan["ranks_split"], still["ranks_split"], npy.get("ranks_split"), npy.get("slices_per_rank")))
    rss = os.path.join(t, "pr", "rss")
    r = subprocess.run(MPIRUN + ["-n", "2", "sh", "-c", 'exec /usr/bin/time -f %%M -o %s.$OMPI_COMM_WORLD_RANK "$@"'
                                 % rss, "sh", CTM, "build", *args, "--quiet", "-o", out], capture_output=True, text=True)
    peaks = [int(open(rss + ".%d" % k).read().split()[-1]) * 1024 for k in (0, 1) if os.path.exists(rss + ".%d" % k)]
    ratio = plan["per_rank_peak_memory_bytes"] / max(peaks) if peaks else 0
    print("# plan --ranks 2: per-rank peak predicted %.1f MiB, measured %s MiB (%.2f)"
          % (plan["per_rank_peak_memory_bytes"] / 2**20, [round(p / 2**20, 1) for p in peaks], ratio))
    check(r.returncode == 0 and len(peaks) == 2 and 0.75 <= ratio <= 1.25,
          "plan --ranks 2: the per-rank peak memory within 25% of each rank's peak RSS", (r.stderr[-300:], ratio))


def test_whole_table_files(t):
    """.df3 (one scale: two passes, a reduction) and .npy beside the others, and what rank 0 builds alone."""
    still = ["build", "--size", "64", "--depths", "0.1:1:4", "--threads", "1", "--quiet"]
    anim3 = ["build", "--size", "64", "--depths", "0.1:1:4", "--loop", "2", "--frames", "3", "--threads", "1",
             "--quiet"]
    for label, args, names, ranks in (
            ("a still's .df3, .npy and .exr (depth units)", still, ["s.npy", "s.df3", "e.exr"], (2, 3)),
            ("an animation's .npy and .df3 (slices)", ANIM, ["b.npy", "b.df3"], (2, 3)),
            ("an animation's .df3 beside .exr (frames)", anim3, ["c.df3", "f.exr"], (2, 3)),
            ("a .npy with --resume (rank 0 alone)", anim3 + ["--resume"], ["r.npy"], (2,))):
        one = os.path.join(t, "o_" + names[0])
        os.makedirs(one)
        subprocess.run([CT, *args, *outs(one, names)], check=True)
        for n in ranks:
            d = os.path.join(t, "m%d_%s" % (n, names[0]))
            os.makedirs(d)
            r = mpi(n, args + outs(d, names))
            bad = compare_dirs(one, d)
            check(r.returncode == 0 and not bad, "mpirun -n %d, %s: equal to one process" % (n, label),
                  (r.returncode, r.stderr[-300:], bad[:5]))


def test_shared_npy(t):
    still = ["build", "--size", "64", "--depths", "0.1:1:7", "--threads", "1"]
    for label, args, names, how in (
            ("a still's depths", still, ["s.npy"], "slices"),
            ("an animation's slices", ANIM, ["n.npy"], "slices"),
            ("an animation's frames beside .exr and .vdb", ANIM, ["m.npy", "m.exr", "m.vdb"], "frames"),
            ("an animation under a low sun (shadows; their shares in the sidecar)", ANIM + ["--sun-elevation", "7"],
             ["w.npy"], "slices")):
        one = os.path.join(t, "sh_one_" + names[0])
        os.makedirs(one)
        subprocess.run([CT, *args, *outs(one, names)], check=True, capture_output=True)
        for n in (1, 2, 3):
            d = os.path.join(t, "sh%d_%s" % (n, names[0]))
            os.makedirs(d)
            r = mpi(n, [a for a in args if a != "--quiet"] + outs(d, names))
            bad = compare_dirs(one, d)
            told = n == 1 or ("%d ranks built %s" % (n, how)) in r.stderr
            check(r.returncode == 0 and not bad and told,
                  "mpirun -n %d, %s: the .npy written in place by the ranks (MPI-IO), equal to one process" % (n, label),
                  (r.returncode, r.stderr[-300:], bad[:5]))


def on_full_disk(t, name, size, ranks, args, ext, what, words):
    """A build on a tiny tmpfs: exit 1, every word in the message, nothing left there."""
    small = os.path.join(t, name)
    os.makedirs(small)
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=" + size, "tmpfs", small]).returncode != 0:
        print("# no tmpfs mount (not root?): the full-disk check is skipped")
        return
    try:
        r = mpi(ranks, args + ["-o", os.path.join(small, "f" + ext)], timeout=120)
        left = os.listdir(small)
        check(r.returncode == 1 and all(w in r.stderr for w in words) and not left,
              "%s on a full disk: every rank stops (no rank waits on slices owed), exit 1, the reason named, nothing "
              "left" % what, (r.returncode, r.stderr[-400:], left))
    finally:
        subprocess.run(["umount", small])


def sigterm_midway(t, name, args, label):
    """SIGTERM to mpirun once a temporary appears: non-zero exit, no hang, nothing left."""
    d = os.path.join(t, name)
    os.makedirs(d)
    p = subprocess.Popen(MPIRUN + ["-n", "2", CTM] + args,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=d)
    t0 = time.time()
    while time.time() - t0 < 120 and not glob.glob(os.path.join(d, "*.tmp.*")) and p.poll() is None:
        time.sleep(0.05)
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    err = p.communicate(timeout=120)[1]
    time.sleep(0.5)
    check(p.returncode != 0 and not os.listdir(d), "SIGTERM to mpirun while %s: non-zero exit, no hang, nothing left"
          % label, (p.returncode, err[-300:], os.listdir(d)))


def test_share_faults(t):
    small_anim = ["build", "--size", "96", "--depths", "0.1:1:6", "--loop", "2", "--frames", "8", "--threads", "1",
                  "--quiet"]
    on_full_disk(t, "small_npy", "400k", 2, small_anim, ".npy", "a .npy every rank writes in place", ["disk", "rank"])
    on_full_disk(t, "small_units", "300k", 3, ["build", "--size", "96", "--depths", "0.1:1:12", "--threads", "1",
                                               "--quiet"], ".exr", "a still's .exr in depth units", ["No space left"])
    big = ["build", "--size", "1024", "--threads", "1", "--quiet"]
    sigterm_midway(t, "sig_units", big + ["--depths", "0.1:1:48", "-o", "s.exr", "-o", "s.vdb"],
                   "a still is built in depth units")
    sigterm_midway(t, "sig_npy", big + ["--depths", "0.1:1:96", "-o", "s.npy"], "the ranks write one .npy")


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
    # the signal goes once 2 of 48 frames are written: a run that finishes
    # first would have to write 46 more in the time mpirun takes to pass it
    # on, so no machine is fast enough to make this pass or fail by speed
    args = ["build", "--size", "512", "--depths", "0.1:1:16", "--loop", "2", "--frames", "48", "--threads", "1",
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
    check(p.returncode != 0 and not left and frames < 48,
          "SIGTERM to mpirun stops every rank: non-zero exit, no temporaries, %d of 48 frames kept" % frames,
          (p.returncode, err[-300:], left))
    r = mpi(3, args + ["--resume"] + outs(d, ["k.exr", "k.vdb"]))
    bad = compare_dirs(one, d)
    check(r.returncode == 0 and not bad, "--resume with 3 ranks after 2 were stopped: equal to one process",
          (r.returncode, r.stderr[-300:], bad[:5]))


def test_sigkill_resume(t):
    """A rank killed outright (SIGKILL: no clean-up): --resume with another R completes it, equal to one process."""
    one, d = os.path.join(t, "kill_one"), os.path.join(t, "kill")
    os.makedirs(one), os.makedirs(d)
    args = ["build", "--size", "384", "--depths", "0.1:1:12", "--loop", "2", "--frames", "10", "--threads", "1",
            "--quiet"]
    subprocess.run([CT, *args, *outs(one, ["q.exr", "q.vdb"])], check=True)
    p = subprocess.Popen(MPIRUN + ["-n", "2", CTM] + args + outs(d, ["q.exr", "q.vdb"]),
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while time.time() - t0 < 120 and len(glob.glob(os.path.join(d, "q.0*.vdb"))) < 2 and p.poll() is None:
        time.sleep(0.05)
    ranks = subprocess.run(["pgrep", "-f", "caustab-mpi build --size 384"], capture_output=True, text=True).stdout.split()
    killed = [r for r in ranks if "OMPI_COMM_WORLD_RANK=1" in open("/proc/%s/environ" % r, "rb").read().decode(
        "latin-1").replace("\0", " ")] if ranks else []
    for r in killed[:1]:
        os.kill(int(r), signal.SIGKILL)
    p.communicate(timeout=120)
    r = mpi(3, args + ["--resume"] + outs(d, ["q.exr", "q.vdb"]))
    stale = [f for f in os.listdir(d) if ".tmp." in f]  # a killed process cannot remove its temporaries
    for f in stale:
        os.unlink(os.path.join(d, f))
    bad = compare_dirs(one, d)
    check(len(killed) == 1 and p.returncode != 0 and r.returncode == 0 and not bad,
          "rank 1 killed by SIGKILL mid-run; --resume with 3 ranks: equal to one process (%d stale temporaries of the "
          "killed rank left beside)" % len(stale), (killed, p.returncode, r.returncode, r.stderr[-300:], bad[:5]))


def main():
    if not needs("mpi: ranks equal one process", "mpirun", "pyopenvdb"):
        return status()
    if not os.path.exists(CTM):
        check(False, "mpi: build/caustab-mpi is built", "make mpi builds it (make test does)")
        return status()
    t = tempfile.mkdtemp()
    try:
        test_animation(t)
        test_depth_units(t)
        test_plan_ranks(t)
        test_whole_table_files(t)
        test_shared_npy(t)
        test_share_faults(t)
        test_failing_rank(t)
        test_input_on_one_rank(t)
        test_sigterm_resume(t)
        test_sigkill_resume(t)
    finally:
        shutil.rmtree(t, ignore_errors=True)
    return status()


if __name__ == "__main__":
    sys.exit(main())
