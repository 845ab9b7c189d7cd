"""What the Python benchmarks share: where example-robot-data is in the project's .venv, what machine this is, and
how a report is written."""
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
