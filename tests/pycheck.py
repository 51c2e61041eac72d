"""The harness of the Python tests, like check.h for the C ones: each check
prints "PASS name" or "FAIL name: detail" for tests/run.sh to count, and a
group of checks whose independent reader is not installed prints
"SKIP name: needs TOOL (apt-get install PACKAGE)" -- a failure instead when
the environment variable CI is set (CI runs .ci/run with CI=true: there a
missing reader is a broken set-up, not a choice).
CT is the caustab under test ($CAUSTAB, else build/caustab)."""
import importlib.util
import os
import shutil

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CT = os.environ.get("CAUSTAB", os.path.join(ROOT, "build", "caustab"))
_failed = [0]

# The independent readers and tools the checks run, and the Debian package
# of each (scripts/setup.sh installs them all).
TOOLS = {
    "povray": ("command", "povray"),
    "blender": ("command", "blender"),
    "mpirun": ("command", "openmpi-bin"),
    "exrheader": ("command", "openexr"),
    "vdb_print": ("command", "libopenvdb-tools"),
    "vdb_render": ("command", "libopenvdb-tools"),
    "gnuplot": ("command", "gnuplot-nox"),
    "OpenImageIO": ("module", "python3-openimageio"),
    "pyopenvdb": ("module", "python3-openvdb"),
}


def check(cond, name, detail=""):
    print(("PASS " if cond else "FAIL ") + name + ("" if cond else ": " + str(detail)[:400]))
    _failed[0] += 0 if cond else 1


def present(tool):
    kind, _ = TOOLS[tool]
    return shutil.which(tool) is not None if kind == "command" else importlib.util.find_spec(tool) is not None


def needs(name, *tools):
    """Whether the checks called name can run: every tool present. If not,
    says which are missing and the packages that bring them (SKIP, or FAIL
    under CI) and returns False."""
    missing = [t for t in tools if not present(t)]
    if not missing:
        return True
    packages = sorted({TOOLS[t][1] for t in missing})
    what = "%s: needs %s (apt-get install %s)" % (name, ", ".join(missing), " ".join(packages))
    if os.environ.get("CI"):
        check(False, what, "a missing reader fails under CI")
    else:
        print("SKIP " + what)
    return False


def status():
    """The exit status of the test program: 1 if any check failed."""
    return 1 if _failed[0] else 0
