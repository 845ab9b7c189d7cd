#!/usr/bin/env python3
"""The instruction-count gate: instructions per evaluation of our RNEA, the adjoint torque row, the DGC all-torque
gradient and the full torque Jacobian on Talos (floating base) and serial:80, counted by valgrind's callgrind in the
cmtm-profile driver and compared with a committed baseline at +-3 %.

Instruction counts repeat exactly on a loaded machine where times move by 30 %, so this gate catches a 5 % change
that the wall-clock gates of `cmtm-bench check` cannot tell from noise. Faster than the baseline by more than the
tolerance fails too: the baseline is then stale and must be re-recorded (--update), so that the next slowdown is
measured from where the code really is.

What is counted: the instructions of the cmtm-profile binary itself (our library and Eigen, which it links
statically), per evaluation as (count at N + 100 iterations - count at N iterations) / 100, so that start-up and
model loading cancel. glibc's routines (memset, sincos) are reported but not gated: glibc picks their variant by
CPU kind (AVX2, AVX-512), which would move the gate between two machine kinds with the same code.

The counts depend on the compiler and its flags: the baseline records both (with the machine and git revision)
and a build with another compiler is refused with exit 2 instead of being compared.

Usage: instruction_gate.py [--profile build/bench/cmtm-profile] [--baseline results/instruction_counts.json]
                           [--update] [--tolerance 0.03] [--cases NAME,...] [--planted-slowdown P]
Exit codes: 0 within tolerance (or baseline written), 1 a count outside it, 2 bad usage or environment.
"""
import argparse
import datetime
import glob
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PARTS = ["rnea", "row-adjoint", "dgc", "full", "fd-grad", "fd-full", "hvp"]
# (case name, model argument, floating base)
MODELS = [("talos", "robots:talos_data/robots/talos_full_v2.urdf", True), ("serial:80", "serial:80", False)]
ITERATIONS = 10  # the lower count; the upper one is ITERATIONS + 100


def fail(message):
    print(f"instruction_gate: {message}", file=sys.stderr)
    sys.exit(2)


def robots_dir():
    found = sorted(glob.glob(os.path.join(ROOT, ".venv/lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots")))
    return found[0] if found else None


def model_path(spec):
    if not spec.startswith("robots:"):
        return spec
    base = robots_dir()
    if base is None:
        fail("example-robot-data is not in .venv (bash scripts/setup.sh --peers)")
    path = os.path.join(base, spec[len("robots:"):])
    if not os.path.isfile(path):
        fail(f"{path}: not found")
    return path


def build_info(profile):
    """Compiler, its version and the flags of the build that made `profile` (from its CMakeCache.txt)."""
    cache = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(profile))), "CMakeCache.txt")
    entries = {}
    if os.path.isfile(cache):
        for line in open(cache, encoding="utf-8", errors="replace"):
            m = re.match(r"^([A-Za-z_]+):[A-Z]+=(.*)$", line.strip())
            if m:
                entries[m.group(1)] = m.group(2)
    compiler = entries.get("CMAKE_CXX_COMPILER", "c++")
    build_type = entries.get("CMAKE_BUILD_TYPE", "")
    flags = " ".join(x for x in [entries.get("CMAKE_CXX_FLAGS", ""),
                                 entries.get(f"CMAKE_CXX_FLAGS_{build_type.upper()}", "")] if x)
    try:
        version = subprocess.run([compiler, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        version = "unknown"
    return {"compiler": version, "build_type": build_type, "flags": flags}


def machine_info():
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        rev = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        rev += "+dirty" if dirty else ""
    except OSError:
        rev = "unknown"
    valgrind = subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip()
    return {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform(), "git_revision": rev,
            "valgrind": valgrind, "date": datetime.date.today().isoformat()}


def counts(profile, part, model, floating, iterations, planted, tmp):
    """(own-binary instructions, all instructions) of one cmtm-profile run under callgrind."""
    out = os.path.join(tmp, "callgrind.out")
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", profile, part, model, str(iterations)]
    if floating:
        cmd.append("floating")
    if planted:
        cmd += ["--planted-slowdown", str(planted)]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        fail(f"{' '.join(cmd)} failed (exit {run.returncode}):\n{run.stderr[-2000:]}")
    report = subprocess.run(["callgrind_annotate", "--threshold=100", out], capture_output=True, text=True).stdout
    binary = os.path.realpath(profile)
    own = total = 0
    for line in report.splitlines():
        m = re.match(r"^\s*([\d,]+)\s+(?:\([^)]*\)\s+)?\S.*\[(.*)\]\s*$", line)
        if not m:
            continue
        n = int(m.group(1).replace(",", ""))
        total += n
        if os.path.realpath(m.group(2)) == binary:
            own += n
    if own == 0:
        fail(f"callgrind_annotate listed no function of {binary}: is it built with symbols?")
    return own, total


def measure(profile, cases, planted):
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, spec, floating in MODELS:
            for part in PARTS:
                key = f"{part}@{name}"
                if cases and key not in cases and name not in cases and part not in cases:
                    continue
                model = model_path(spec)
                lo = counts(profile, part, model, floating, ITERATIONS, planted, tmp)
                hi = counts(profile, part, model, floating, ITERATIONS + 100, planted, tmp)
                own, total = ((h - l) / 100.0 for h, l in zip(hi, lo))
                results[key] = {"instructions": own, "library_instructions": total - own}
                print(f"  {key:<22} {own:>12.0f} instructions/evaluation (+ {total - own:.0f} in shared libraries)",
                      flush=True)
    return results


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--profile", default=os.path.join(ROOT, "build/bench/cmtm-profile"))
    ap.add_argument("--baseline", default=os.path.join(ROOT, "results/instruction_counts.json"))
    ap.add_argument("--update", action="store_true", help="write the measured counts as the new baseline")
    ap.add_argument("--tolerance", type=float, default=0.03, help="relative band around the baseline (0.03)")
    ap.add_argument("--cases", default="", help="comma-separated PART@MODEL, PART or MODEL names (default: all)")
    ap.add_argument("--planted-slowdown", type=int, default=0,
                    help="percent of extra work planted in the driver (the gate's own test)")
    args = ap.parse_args()
    for tool in ("valgrind", "callgrind_annotate"):
        if shutil.which(tool) is None:
            fail(f"{tool} not found (bash scripts/setup.sh installs valgrind)")
    if not os.access(args.profile, os.X_OK):
        fail(f"{args.profile}: no cmtm-profile driver (bash scripts/build.sh)")
    if not 0 < args.tolerance < 1:
        fail(f"--tolerance must be in (0, 1), got {args.tolerance}")
    cases = {c for c in args.cases.split(",") if c}
    known = {f"{p}@{m[0]}" for p in PARTS for m in MODELS} | set(PARTS) | {m[0] for m in MODELS}
    if cases - known:
        fail(f"unknown case(s) {', '.join(sorted(cases - known))}; valid: {', '.join(sorted(known))}")
    build = build_info(args.profile)
    baseline = None
    if not args.update:
        try:
            baseline = json.load(open(args.baseline))
        except (OSError, ValueError) as e:
            fail(f"{args.baseline}: cannot read the baseline ({e}); record one with --update")
        if baseline.get("build", {}).get("compiler") != build["compiler"] or baseline["build"].get("flags") != build["flags"]:
            fail(f"{args.baseline}: recorded with '{baseline.get('build', {}).get('compiler')}' "
                 f"[{baseline.get('build', {}).get('flags')}], this build uses '{build['compiler']}' [{build['flags']}]: "
                 "instruction counts of two compilers are not comparable; re-record with --update")
    print(f"instruction_gate: callgrind counts per evaluation ({build['compiler']}, {build['flags']})", flush=True)
    measured = measure(args.profile, cases, args.planted_slowdown)
    if args.update:
        doc = {"what": "instructions per evaluation of the cmtm-profile binary's own code (callgrind); "
                       "scripts/instruction_gate.py", "tolerance": args.tolerance, "build": build,
               "machine": machine_info(), "counts": measured}
        with open(args.baseline, "w") as f:
            json.dump(doc, f, indent=2, sort_keys=True)
            f.write("\n")
        print(f"instruction_gate: baseline written to {args.baseline}")
        return 0
    bad = []
    print(f"\n| case | baseline | measured | change |\n|---|---|---|---|")
    for key, m in measured.items():
        ref = baseline["counts"].get(key, {}).get("instructions")
        if ref is None:
            fail(f"{args.baseline}: no baseline for {key}; re-record with --update")
        change = m["instructions"] / ref - 1.0
        flag = "" if abs(change) <= args.tolerance else (" SLOWER" if change > 0 else " FASTER (stale baseline)")
        print(f"| {key} | {ref:.0f} | {m['instructions']:.0f} | {change * 100:+.2f} %{flag} |")
        if flag:
            bad.append((key, change))
    if bad:
        for key, change in bad:
            what = "more" if change > 0 else "fewer"
            print(f"instruction_gate: {key}: {abs(change) * 100:.1f} % {what} instructions than the baseline "
                  f"(tolerance {args.tolerance * 100:.0f} %)" +
                  ("" if change > 0 else "; if the gain is intended, re-record with --update"), file=sys.stderr)
        return 1
    print(f"instruction_gate: all {len(measured)} counts within {args.tolerance * 100:.0f} % of the baseline")
    return 0


if __name__ == "__main__":
    sys.exit(main())
