"""The harness of the Python tests, like check.h for the C ones: each check
prints "PASS name" or "FAIL name: detail" for tests/run.sh to count.
CT is the caustab under test ($CAUSTAB, else build/caustab)."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CT = os.environ.get("CAUSTAB", os.path.join(ROOT, "build", "caustab"))
_failed = [0]


def check(cond, name, detail=""):
    print(("PASS " if cond else "FAIL ") + name + ("" if cond else ": " + str(detail)[:400]))
    _failed[0] += 0 if cond else 1


def status():
    """The exit status of the test program: 1 if any check failed."""
    return 1 if _failed[0] else 0
