"""caustab plan and the memory budget.

- the predicted peak memory is within 25% of the peak RSS the build really
  has (os.wait4's getrusage of the child), for .npy, .exr and .vdb builds;
- the predicted output bytes are within 10% of the files written;
- a build over --max-memory is refused before it allocates (its peak RSS
  stays far below the table), with the estimate and what to change, and
  nothing is written;
- geometric depths are dense near the surface.
No check here depends on the machine's speed: the predicted time is
compared with the wall time in make bench (scripts/bench_plan.py).
Prints PASS/FAIL lines.
"""
import json, os, subprocess, sys, tempfile
import numpy as np

from pycheck import CT, ROOT, check, status


def measured(args):
    """(peak RSS bytes, exit status, stderr) of one caustab run."""
    p = subprocess.Popen([CT, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err = p.stderr.read().decode()
    _, status, usage = os.wait4(p.pid, 0)
    p.stderr.close()
    return usage.ru_maxrss * 1024, os.waitstatus_to_exitcode(status), err


def du(prefix):
    d, stem = os.path.split(prefix)
    return sum(os.path.getsize(os.path.join(d, f)) for f in os.listdir(d) if f.startswith(stem + "."))


def main():
    t = tempfile.mkdtemp()
    common = ["--size", "384", "--depths", "0.05:1.5:48", "--quiet"]
    for fmt in ("npy", "exr", "vdb"):
        out = os.path.join(t, fmt, "t." + fmt)
        os.makedirs(os.path.dirname(out))
        plan = json.loads(subprocess.run([CT, "plan", *common[:-1], "-o", out, "--json"], capture_output=True,
                                         text=True).stdout)
        rss, rc, _ = measured(["build", *common, "-o", out])
        ratio = plan["peak_memory_bytes"] / rss
        print("# %s: predicted %.1f MiB, measured %.1f MiB (%.2f); predicted %d bytes, wrote %d"
              % (fmt, plan["peak_memory_bytes"] / 2**20, rss / 2**20, ratio, plan["output_bytes"],
                 du(os.path.join(t, fmt, "t"))))
        check(rc == 0 and 0.75 <= ratio <= 1.25, "plan: peak memory within 25%% (.%s)" % fmt, ratio)
        br = plan["output_bytes"] / max(1, du(os.path.join(t, fmt, "t")))
        check(0.9 <= br <= 1.1, "plan: output bytes within 10%% (.%s)" % fmt, "%.3f" % br)
    keys = {"peak_memory_bytes", "predicted_seconds", "wavelength", "transforms", "output_bytes", "warnings"}
    check(keys <= set(plan), "plan --json has the fields scripts rely on", sorted(plan))

    # warnings in --json whether or not --strict (a loop that freezes modes; a
    # fixed wavelength the screen aliases at), only the quantities that apply
    def plan_of(*args):
        r = subprocess.run([CT, "plan", "--size", "64", "--depths", "0.5", *args, "--json", "-o",
                            os.path.join(t, "w.npy")], capture_output=True, text=True)
        return r.returncode, json.loads(r.stdout or "{}"), r.stderr
    rc, frozen, _ = plan_of("--loop", "0.05", "--frames", "2")
    rc_strict, frozen_strict, err = plan_of("--loop", "0.05", "--frames", "2", "--strict")
    _, aliased, _ = plan_of("--surface", "sine", "--sine-period", "0.125", "--amplitude", "0.05", "--propagator", "asm",
                            "--wavelength", "0.0001")
    kinds = lambda p: [w["kind"] for w in p.get("warnings", [])]
    check(rc == 0 and kinds(frozen) == ["frozen"] and rc_strict == 2 and kinds(frozen_strict) == ["frozen"]
          and "under --strict" in err and "aliasing" in kinds(aliased),
          "plan --json lists the warnings a build gives, strict or not (strict: exit 2 after the plan)",
          (kinds(frozen), rc_strict, kinds(aliased), err))
    rc_mem, mem, _ = plan_of("--max-memory", "1K")
    text = subprocess.run([CT, "plan", "--size", "64", "--depths", "0.5", "--max-memory", "1K", "-o",
                           os.path.join(t, "w.npy")], capture_output=True, text=True).stdout
    check(rc_mem == 0 and kinds(mem) == ["memory"] and "would be refused" in mem["warnings"][0]["message"]
          and mem["peak_memory_bytes"] > 1024 and "warning     memory:" in text,
          "plan says (text and --json) that a build over --max-memory would be refused, and still plans it",
          (kinds(mem), text[:200]))
    _, beam, _ = plan_of()
    _, asm, _ = plan_of("--propagator", "asm")
    _, fresnel, _ = plan_of("--propagator", "fresnel")
    check(beam["wavelength"] is None and beam["lambda_min"] is None and beam["fresnel_error_rad"] is None
          and asm["wavelength"] > 0 and asm["fresnel_error_rad"] is None and fresnel["fresnel_error_rad"] is not None,
          "plan --json gives only what applies: no wavelength for beams, a Fresnel error for fresnel only",
          (beam.get("wavelength"), asm.get("fresnel_error_rad"), fresnel.get("fresnel_error_rad")))

    # 4096^2 x 400 would need ~27 GiB; refused before allocating, the process
    # stays far below even one 4096^2 complex buffer (128 MiB)
    rss, rc, err = measured(["build", "--size", "4096", "--depths", "0:2:400", "--max-memory", "1G",
                             "-o", os.path.join(t, "big.vdb")])
    check(rc == 2 and "needs about" in err and "--max-memory" in err and "depth count" in err
          and rss < 64 * 2**20 and not any(f.startswith("big") for f in os.listdir(t)),
          "an oversized build is refused before allocating, saying what to change",
          "%.0f MiB: %s" % (rss / 2**20, err))
    r = subprocess.run([CT, "build", "--quiet", "--size", "32", "--depths", "geom:0.01:2:6", "-o", os.path.join(t, "g.npy")],
                       capture_output=True, text=True)
    z = np.array(json.load(open(os.path.join(t, "g.json")))["depths"])
    ratios = z[1:] / z[:-1]
    check(r.returncode == 0 and abs(z[0] - 0.01) < 1e-15 and z[-1] == 2 and np.ptp(ratios) < 1e-9,
          "geometric depths geom:Z0:Z1:COUNT", z)
    return status()


if __name__ == "__main__":
    sys.exit(main())
