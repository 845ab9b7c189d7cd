#!/usr/bin/env python3
"""CLI-level fuzzing: mutates whole command lines and their input files and runs the real cmtm-bench on them.

The libFuzzer harnesses of this directory feed bytes to one reader each; this harness drives the commands end to
end (option parsing, the input gate, readers, the computation, the output gate), where the second hostile-input
round found its defects. Seeds are the command lines of the corpus fixtures/bad/cases.tsv and a list of good
commands (GOOD below). Each execution takes a seed and applies one to three mutations:
  - a numeric token becomes an extreme value (nan, inf, 1e308, 1e-308, -0, 2^63, ...);
  - a token is dropped, duplicated, or replaced by an option or a value seen in another seed;
  - a path becomes a special file (a FIFO, /dev/zero, /dev/stdin, a directory, a missing file, '-');
  - an input file (JSON, URDF, CSV) is copied and one of its values, keys, attributes or cells mutated (JSON numbers
    to extremes, strings to names with separators, quotes and non-ASCII text; keys deleted or duplicated;
    arrays lengthened or emptied; URDF attributes to extremes; bytes flipped).
Commands whose work grows with their options run with a budget appended last (--max-iterations 3, --states <= 2),
and report, robots, check and scale are left out (their runs take minutes; their inputs are the same readers).

A finding is any of: a signal (crash), no exit within the time limit (hang), an exit code other than 0, 1 or 2,
an "unexpected failure" (an exception no reader translated), exit 2 without an "error:" line, nan/inf/null written
with exit 0 (JSON on standard output, any JSON or CSV file the command wrote), or a temporary file left behind. Findings are saved
under --findings (one directory per finding: the command line, the mutated input files, stdout and stderr);
fixtures/fuzz/cli/ keeps the ones worth replaying, and --replay runs them.

Usage: cli_fuzz.py BIN FIXTURES [--seed S] [--executions N | --seconds T] [--findings DIR] [--replay DIR]
Exit code 1 when there was a finding. Deterministic for a given seed (the commands' own timing aside).
"""
import argparse
import json
import math
import os
import random
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

EXTREMES = ["nan", "inf", "-inf", "1e308", "-1e308", "1e-308", "5e-324", "-0", "0", "-1", "1e300", "1e-300",
            "9223372036854775808", "4294967302", "2147483648", "-2147483649", "1e400", "0x10", "1,2", "", " ", "+1",
            "1e", "١"]
WEIRD_STRINGS = ["", " ", "x*2", "a,b", "c:d", 'q"uote', "=cmd", "inf", "nan", "caf\u00e9", "\u00e9\u00e9\u00e9",
                 "\U0001F916", "a\nb", "a\tb", "../../etc/passwd", "-", "torque", "link1", "x" * 5000,
                 "\u202e", "\\", "&#233;", "<a>"]
JSON_NUMBERS = [float("nan"), float("inf"), 1e308, -1e308, 1e-308, 5e-324, 0.0, -0.0, -1.0, 1e300, 2 ** 63, 2 ** 31,
                -2 ** 31 - 1, 4294967302, 1e9, 1e-9, 3]
HEAVY = {"report", "robots", "check", "scale"}
# Seconds before a run counts as a hang, times CMTM_TIMEOUT_SCALE (scripts/sanitize.sh: 5; tests/cli/bad_input_test.sh
# says why).
TIMEOUT = 30 * int(os.environ.get("CMTM_TIMEOUT_SCALE", "1"))

# Good commands the corpus does not have (it is mostly failing cases): each reaches a computation.
GOOD = [
    "info {fix}/serial_arm.urdf --json --out {out}/m.json",
    "info {fix}/branching_tree.json",
    "eval -m {fix}/serial_arm.urdf -q torque --state {fix}/states/serial_arm.json --out {out}/e.json",
    "eval -m humanoid -q zmp:0.1 --seed 3 --method fd --fd-step 1e-6",
    "eval -m spherical:3:tangent -q link:link3 --method autodiff",
    "grad -m humanoid --cost torque*0.01,zmp:0,0.05*10 --seed 2 --out {out}/g.json",
    "grad -m {fix}/floating_quadruped.urdf --cost position:base:0,0,1 --method fd",
    "validate -m serial:5 --states 1 --json {out}/v.json --csv {out}/v.csv",
    "validate -m tree:6:tangent --states 1 --no-gradients",
    "optimize -s {fix}/scenarios/small-arm.json --out {out}/o",
    "identify -s {fix}/scenarios/humanoid-pe.json --out {out}/i",
    "methods --json --out {out}/methods.json",
]


def seeds(fixtures):
    """(corpus command lines, good command lines), paths expanded, heavy commands left out."""
    bad = os.path.join(fixtures, "bad")
    out = []
    for line in open(os.path.join(bad, "cases.tsv"), encoding="utf-8"):
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.rstrip("\n").split("\t")
        if len(parts) >= 4:
            out.append(parts[3])
    def expand(lines):
        expanded = []
        for args in lines:
            if "{gen}" in args:
                continue  # the corpus runner's generated inputs (FIFOs, 2 GiB files) are not fuzzed from here
            args = args.replace("{bad}", bad).replace("{fix}", fixtures)
            argv = ["" if a == "''" else a for a in args.split(" ")]
            if argv and argv[0] not in HEAVY:
                expanded.append(argv)
        return expanded

    return expand(out), expand(GOOD)


class Mutator:
    def __init__(self, rng, work, pool):
        self.rng, self.work, self.pool, self.files = rng, work, pool, 0

    def new_path(self, suffix):
        self.files += 1
        return os.path.join(self.work, f"input{self.files}{suffix}")

    def mutate_json(self, value):
        """One mutation somewhere in a parsed JSON document (returns the new document)."""
        nodes = []

        def walk(v, parent, key):
            nodes.append((v, parent, key))
            if isinstance(v, dict):
                for k in list(v):
                    walk(v[k], v, k)
            elif isinstance(v, list):
                for i, x in enumerate(v):
                    walk(x, v, i)

        walk(value, None, None)
        v, parent, key = self.rng.choice(nodes)
        r = self.rng.random()
        if isinstance(v, bool) or v is None:
            new = self.rng.choice([1, "true", None, [], {}])
        elif isinstance(v, (int, float)):
            new = self.rng.choice(JSON_NUMBERS + [str(v), [v], None, True])
        elif isinstance(v, str):
            new = self.rng.choice(WEIRD_STRINGS + [1, None])
        elif isinstance(v, list):
            if r < 0.3:
                new = []
            elif r < 0.6 and v:
                new = v + [v[-1]] * self.rng.choice([1, 2, 1000])
            elif v:
                new = v[:-1]
            else:
                new = [1]
        else:  # dict
            if v and r < 0.4:
                k = self.rng.choice(list(v))
                v = dict(v)
                del v[k]
                new = v
            elif r < 0.7:
                new = dict(v, **{self.rng.choice(WEIRD_STRINGS[1:]): self.rng.choice(JSON_NUMBERS)})
            else:
                new = [v]
        if parent is None:
            return new
        parent[key] = new
        return value

    def mutate_file(self, path):
        """A mutated copy of an input file; the path of the copy."""
        suffix = os.path.splitext(path)[1]
        try:
            text = open(path, "rb").read()
        except OSError:
            return path
        new = self.new_path(suffix or ".txt")
        if suffix == ".json" and self.rng.random() < 0.85:
            try:
                doc = json.loads(text)
                for _ in range(self.rng.choice([1, 1, 2, 3])):
                    doc = self.mutate_json(doc)
                out = json.dumps(doc, ensure_ascii=False)
                if self.rng.random() < 0.1:  # a duplicate key (json.dumps cannot write one)
                    out = re.sub(r'\{"([^"]+)": ', lambda m: '{"%s": 0, "%s": ' % (m.group(1), m.group(1)), out, count=1)
                open(new, "w", encoding="utf-8", errors="surrogatepass").write(out)
                return new
            except (ValueError, RecursionError):
                pass
        data = bytearray(text)
        if suffix in (".urdf", ".xml") and self.rng.random() < 0.7:
            s = data.decode("utf-8", "replace")
            attrs = list(re.finditer(r'="([^"]*)"', s))
            if attrs:
                m = self.rng.choice(attrs)
                repl = self.rng.choice(EXTREMES + WEIRD_STRINGS + ["1 2", "0 0 0", "nan nan nan", "1e308 0 0"])
                repl = repl.replace('"', "&quot;").replace("<", "&lt;")
                s = s[:m.start(1)] + repl + s[m.end(1):]
                open(new, "w", encoding="utf-8").write(s)
                return new
        if suffix == ".csv" and self.rng.random() < 0.7:
            s = data.decode("utf-8", "replace").split("\n")
            if len(s) > 1:
                row = self.rng.randrange(len(s))
                cells = s[row].split(",")
                cells[self.rng.randrange(len(cells))] = self.rng.choice(EXTREMES + WEIRD_STRINGS)
                s[row] = ",".join(cells)
                open(new, "w", encoding="utf-8").write("\n".join(s))
                return new
        for _ in range(self.rng.choice([1, 2, 4, 8])):  # bytes
            if not data:
                data += b"{"
            k = self.rng.randrange(len(data))
            op = self.rng.random()
            if op < 0.4:
                data[k] = self.rng.randrange(256)
            elif op < 0.7:
                del data[k]
            else:
                data[k:k] = self.rng.choice([b"<a>", b"{", b"[", b"\xff", b"\x00", b'"', b"&#x110000;", b"<?p >"])
        open(new, "wb").write(bytes(data))
        return new

    def special_path(self):
        fifo = os.path.join(self.work, "fifo")
        if not os.path.exists(fifo):
            os.mkfifo(fifo)
        return self.rng.choice([fifo, "/dev/zero", "/dev/stdin", self.work, os.path.join(self.work, "missing.json"),
                                "-", "/dev/null", "/proc/self/mem"])

    def mutate(self, argv):
        """Mostly one mutation, of an input file or a number when the command line has them (a command line broken
        at random mostly tests option parsing, which is CLI11's)."""
        argv = list(argv)
        for _ in range(self.rng.choice([1, 1, 1, 2, 3])):
            if len(argv) < 2:
                break
            files = [k for k in range(1, len(argv)) if os.path.isfile(argv[k])]
            numbers = [k for k in range(1, len(argv)) if re.fullmatch(r"[-+]?[0-9.eE+-]*[0-9][0-9.eE+-]*", argv[k])]
            r = self.rng.random()
            if files and r < 0.55:
                k = self.rng.choice(files)
                argv[k] = self.mutate_file(argv[k])
            elif files and r < 0.6:
                argv[self.rng.choice(files)] = self.special_path()
            elif numbers and r < 0.8:
                argv[self.rng.choice(numbers)] = self.rng.choice(EXTREMES)
            else:
                k = self.rng.randrange(1, len(argv))
                op = self.rng.random()
                if op < 0.4:
                    argv[k] = self.rng.choice(self.pool)
                elif op < 0.7:
                    del argv[k]
                else:
                    argv.insert(k, self.rng.choice(self.pool))
        return argv


def budgeted(argv):
    """The command line with its work bounded (appended last: CLI11 keeps the last value of an option)."""
    argv = list(argv)
    if argv and argv[0] in ("optimize", "identify"):
        argv += ["--max-iterations", "3"]
    if argv and argv[0] == "validate":
        for k, a in enumerate(argv[:-1]):
            if a == "--states":
                try:
                    if not 1 <= int(argv[k + 1]) <= 2:
                        argv[k + 1] = "2"
                except ValueError:
                    pass
    return argv


def non_finite_in(path):
    """A description of the first nan/inf/null a written file holds, or None."""
    try:
        text = open(path, encoding="utf-8").read()
    except (OSError, UnicodeDecodeError):
        return None
    if path.endswith(".json"):
        try:
            doc = json.loads(text)
        except ValueError:
            return None  # not JSON after all (methods --out x.json writes its text form): nothing to check
        stack = [("", doc)]
        while stack:
            where, v = stack.pop()
            # The two nulls our outputs mean: a root link's parent, and "no limit" in a scenario's per-coordinate
            # torque limits (optimize's summary.json geometry, which the plot script reads).
            if v is None and not where.endswith(".parent") and not where.startswith(".geometry.torque_limits["):
                return f"null at {where}"
            if isinstance(v, float) and not math.isfinite(v):
                return f"{v} at {where}"
            if isinstance(v, dict):
                stack += [(f"{where}.{k}", x) for k, x in v.items()]
            elif isinstance(v, list):
                stack += [(f"{where}[{i}]", x) for i, x in enumerate(v)]
        return None
    if path.endswith(".csv"):
        for line_no, line in enumerate(text.split("\n"), 1):
            for cell in re.split(r',(?=(?:[^"]*"[^"]*")*[^"]*$)', line):
                if cell.strip().lower().lstrip("+-") in ("nan", "inf", "infinity"):
                    return f"'{cell}' on line {line_no}"
    return None


def run_one(bin_path, argv, cwd, out_dir):
    argv = [a.replace("{out}", out_dir) for a in argv]
    start = time.monotonic()
    try:
        p = subprocess.run([bin_path] + argv, cwd=cwd, stdin=subprocess.DEVNULL, capture_output=True, timeout=TIMEOUT,
                           start_new_session=True)
        rc, out, err = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:  # subprocess.run has killed the command
        return argv, "hang", f"no exit within {TIMEOUT} s", b"", b""
    seconds = time.monotonic() - start
    text_err = err.decode("utf-8", "replace")
    finding = None
    if rc < 0:
        finding = ("signal", f"killed by signal {-rc}")
    elif rc not in (0, 1, 2):
        finding = ("exit-code", f"exit {rc}")
    elif "unexpected failure" in text_err:
        finding = ("unexpected-failure", text_err.strip().splitlines()[0][:300])
    elif rc == 2 and "error:" not in text_err:
        finding = ("silent-error", "exit 2 without an error line")
    else:
        leftover = [os.path.join(r, f) for r, _, fs in os.walk(cwd) for f in fs if ".tmp." in f]
        if leftover:
            finding = ("leftover", f"temporary files left: {leftover[:3]}")
        elif rc == 0:
            stdout = out.decode("utf-8", "replace")
            bad = None  # JSON on standard output is checked; text tables hold names ("inf" is a fine link name)
            if stdout.lstrip().startswith("{"):
                tmp = os.path.join(cwd, "stdout.json")
                open(tmp, "w", encoding="utf-8").write(stdout)
                bad = non_finite_in(tmp)
                os.remove(tmp)
            for r, _, fs in os.walk(out_dir):
                for f in fs:
                    bad = bad or non_finite_in(os.path.join(r, f))
            if bad:
                finding = ("non-finite", f"exit 0 with {bad}")
    if finding:
        return argv, finding[0], finding[1], out, err
    return argv, None, f"exit{rc} {seconds:.2f}", out, err


def save(findings_dir, k, argv, kind, detail, out, err, work, fixtures):
    """A finding as a directory: finding.json (the command line with its working directory written {work}) and the
    mutated input files it names."""
    d = os.path.join(findings_dir, f"{kind}-{k:05d}")
    os.makedirs(d, exist_ok=True)
    copied = []
    for name in os.listdir(work):
        path = os.path.join(work, name)
        if os.path.isfile(path) and any(path in a for a in argv):
            shutil.copy(path, d)
            copied.append(name)
    saved = [a.replace(work, "{work}").replace(fixtures, "{fix}") for a in argv]
    json.dump({"kind": kind, "detail": detail, "argv": saved, "inputs": copied}, open(os.path.join(d, "finding.json"), "w"),
              indent=1, ensure_ascii=False)
    open(os.path.join(d, "stdout"), "wb").write(out[-20000:])
    open(os.path.join(d, "stderr"), "wb").write(err[-20000:])
    return d


def replay(bin_path, directory):
    """Runs the kept findings of `directory` (one subdirectory each); returns the number that still fail."""
    failing = 0
    for name in sorted(os.listdir(directory)):
        meta = os.path.join(directory, name, "finding.json")
        if not os.path.isfile(meta):
            continue
        f = json.load(open(meta, encoding="utf-8"))
        with tempfile.TemporaryDirectory() as cwd:
            for inp in f["inputs"]:
                shutil.copy(os.path.join(directory, name, inp), cwd)
            argv = [a.replace("{work}", cwd).replace("{fix}", os.path.dirname(os.path.dirname(os.path.abspath(directory))))
                    for a in f["argv"]]
            if os.path.join(cwd, "fifo") in argv:
                os.mkfifo(os.path.join(cwd, "fifo"))
            out_dir = os.path.join(cwd, "out")
            os.mkdir(out_dir)
            _, kind, detail, _, _ = run_one(bin_path, argv, cwd, out_dir)
        status = "ok" if kind is None else f"STILL {kind}: {detail}"
        failing += kind is not None
        print(f"replay {name}: {status}")
    return failing


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bin")
    ap.add_argument("fixtures")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--executions", type=int, default=0, help="stop after N executions (default: --seconds)")
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("--findings", default=None, help="directory for findings (default: a temporary one, printed)")
    ap.add_argument("--replay", default=None, help="only replay the kept findings of this directory")
    a = ap.parse_args()
    bin_path, fixtures = os.path.realpath(a.bin), os.path.realpath(a.fixtures)
    if a.replay:
        failing = replay(bin_path, a.replay)
        print(f"cli_fuzz replay: {failing} still failing")
        return 1 if failing else 0
    rng = random.Random(a.seed)
    # The commands run on a copy of the fixtures: a mutated command line may name a fixture as its output (a
    # corpus state file was once overwritten that way).
    fixtures_copy = tempfile.mkdtemp(prefix="cli_fuzz_fixtures_")
    shutil.copytree(fixtures, os.path.join(fixtures_copy, "fixtures"), symlinks=True)
    fixtures = os.path.join(fixtures_copy, "fixtures")
    corpus, good = seeds(fixtures)
    base = corpus + good
    pool = sorted({t for argv in base for t in argv[1:] if t.startswith("-") or not os.path.sep in t})
    findings_dir = a.findings or tempfile.mkdtemp(prefix="cli_fuzz_findings_")
    os.makedirs(findings_dir, exist_ok=True)
    counts, kinds, executions, start = {}, {}, 0, time.monotonic()
    while (executions < a.executions) if a.executions else (time.monotonic() - start < a.seconds):
        with tempfile.TemporaryDirectory() as work:
            out_dir = os.path.join(work, "out")
            os.mkdir(out_dir)
            m = Mutator(rng, work, pool)
            seed_argv = rng.choice(good if rng.random() < 0.5 else corpus)  # half from commands that succeed
            argv = budgeted(m.mutate(seed_argv))
            argv_run, kind, detail, out, err = run_one(bin_path, argv, work, out_dir)
            executions += 1
            outcome = kind or detail.split(" ")[0]
            counts[outcome] = counts.get(outcome, 0) + 1
            if kind:
                kinds[kind] = kinds.get(kind, 0) + 1
                d = save(findings_dir, executions, argv_run, kind, detail, out, err, work, fixtures)
                print(f"FINDING {kind}: {detail}\n  {shlex.join(argv_run)}\n  saved in {d}", flush=True)
        if executions % 200 == 0:
            print(f"... {executions} executions, {sum(kinds.values())} findings, {time.monotonic() - start:.0f} s", flush=True)
    shutil.rmtree(fixtures_copy, ignore_errors=True)
    total = sum(kinds.values())
    print(f"cli_fuzz: {executions} executions in {time.monotonic() - start:.0f} s (seed {a.seed}, {len(base)} seed "
          f"command lines), {total} findings {kinds if kinds else ''}; outcomes {dict(sorted(counts.items()))}; "
          f"findings in {findings_dir}")
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
