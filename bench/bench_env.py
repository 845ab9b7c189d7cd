"""What the Python benchmarks share: where example-robot-data is in the project's .venv, what machine this is, how a
report is written, and a SciPy objective that counts its calls."""
import glob
import json
import os
import platform

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def robots_dir():
    """example-robot-data's robots/ directory in .venv (installed by scripts/setup.sh --peers), or None."""
    found = glob.glob(os.path.join(ROOT, ".venv", "lib", "python3*", "site-packages", "cmeel.prefix", "share",
                                   "example-robot-data", "robots"))
    return found[0] if found else None


def cpu_model():
    """The CPU's model name, for the reports."""
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor()


def machine():
    """The machine facts every report records."""
    return {"cpu": cpu_model(), "cores": os.cpu_count(), "platform": platform.platform()}


def write_report(directory, name, report):
    """report as JSON in directory/name, written whole or not at all (a temporary file moved into place)."""
    os.makedirs(directory, exist_ok=True)
    target = os.path.join(directory, name)
    with open(target + ".tmp", "w") as f:
        json.dump(report, f, indent=1)
    os.replace(target + ".tmp", target)
    print(f"wrote {target}")


def write_reports(directory, stem, report, md_lines):
    """report as directory/stem.json (write_report) and md_lines as directory/stem.md, which is also printed."""
    write_report(directory, stem + ".json", report)
    with open(os.path.join(directory, stem + ".md"), "w") as f:
        f.write("\n".join(md_lines) + "\n")
    print("\n".join(md_lines))


def optional(x, spec):
    """x formatted by spec, or "-" for None (a value not measured)."""
    return "-" if x is None else format(x, spec)


class CountedObjective:
    """A cost for scipy.optimize.minimize whose fun, jac, hessp and hess count their calls (self.calls). The value and
    the gradient come from one evaluation per new point, the subclass's value_and_gradient(x), which new_point(x,
    value) then sees (to record a trace); product(x, v) and hessian(x) are the subclass's second derivatives."""

    def __init__(self):
        self.calls = {"h": 0, "grad": 0, "hessp": 0, "hess": 0}
        self._x, self._value, self._grad = None, None, None

    def _evaluate(self, x):
        import numpy as np
        if self._x is None or not np.array_equal(x, self._x):
            self._value, self._grad = self.value_and_gradient(x)
            self._x = x.copy()
            self.new_point(self._x, self._value)
        return self._value, self._grad

    def new_point(self, x, value):
        pass

    def fun(self, x):
        self.calls["h"] += 1
        return self._evaluate(x)[0]

    def jac(self, x):
        self.calls["grad"] += 1
        return self._evaluate(x)[1]

    def hessp(self, x, v):
        self.calls["hessp"] += 1
        return self.product(x, v)

    def hess(self, x):
        self.calls["hess"] += 1
        return self.hessian(x)
