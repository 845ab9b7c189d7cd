#!/usr/bin/env python3
"""Checks that the docs and the code say the same thing. Run by the test suite (ctest docs.check).

Usage: check_docs.py [ROOT]   (default: the repository this script is in)

Fails (exit 1, one line per finding, "file:line: what") when
  1. a "docs/theory.md §N" (or §N.M, a list or a range of them) reference names a section that docs/theory.md does not
     have: its numbered headings ("## 5. Jacobians", "### 5.2 ...") are the sections;
  2. a comment or a document cites an issue number (the word issue, or issues, followed by a number): issue numbers
     mean nothing inside the repository, so say what the change was instead;
  3. a library source includes a folder its layer may not use: the allowed edges are the "uses" column of the layer
     table in docs/architecture.md, the same table the page shows. A file of lib/include/cmtm/<layer>/ or
     lib/src/<layer>/ may include "cmtm/<other>/..." (or a private "<other>/..." of lib/src) only if <other> is
     <layer> or listed in its row.
"""
import os
import re
import sys

SCANNED = (".cpp", ".hpp", ".h", ".py", ".pyi", ".sh", ".md", ".txt", ".cmake", ".toml")
SKIPPED_DIRS = {".git", ".venv", "results", "fixtures", "__pycache__", "node_modules"}

SECTION = r"[0-9]+(?:\.[0-9]+)*"
# "theory.md §5", "theory.md` §6, 5.2", "theory.md §3-5, §7", "theory.md §§2.2-2.3"
THEORY_REF = re.compile(r"theory\.md\W{0,3}(§+ ?" + SECTION + r"(?:\s*(?:[-–,]|and)\s*§* ?" + SECTION + r")*)")
ISSUE_REF = re.compile(r"\bissues?\s+#?[0-9]+\b|\bissue\s+#[0-9]+", re.IGNORECASE)
HEADING = re.compile(r"^#{2,6}\s+(" + SECTION + r")\.?\s")
INCLUDE = re.compile(r'^\s*#\s*include\s+"(?:cmtm/)?([a-z_]+)/')


def scanned_files(root):
    for base, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in SKIPPED_DIRS and not d.startswith("build"))
        for name in sorted(files):
            if name.endswith(SCANNED) or name == "CMakeLists.txt":
                yield os.path.join(base, name)


def theory_sections(root):
    sections = set()
    with open(os.path.join(root, "docs", "theory.md"), encoding="utf-8") as f:
        for line in f:
            m = HEADING.match(line)
            if m:
                sections.add(m.group(1))
    return sections


def layer_table(root):
    """{layer: set of layers it may use} from the table of docs/architecture.md (columns layer, folder, ..., uses)."""
    path = os.path.join(root, "docs", "architecture.md")
    allowed, header = {}, None
    with open(path, encoding="utf-8") as f:
        for line in f:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if line.startswith("| layer |"):
                header = cells
                continue
            if header is None or not line.startswith("|") or set(line.strip()) <= set("|-: "):
                if header is not None and not line.startswith("|"):
                    break
                continue
            row = dict(zip(header, cells))
            folder = row.get("folder", "").strip("`/ ")
            uses = row.get("uses", "")
            allowed[folder] = set(re.findall(r"`([a-z_]+)/?`", uses))
    if not allowed:
        raise SystemExit(f"check_docs: no layer table with a 'uses' column in {path}")
    return allowed


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    sections = theory_sections(root)
    allowed = layer_table(root)
    findings = []
    for path in scanned_files(root):
        rel = os.path.relpath(path, root)
        try:
            with open(path, encoding="utf-8") as f:
                lines = f.readlines()
        except UnicodeDecodeError:
            continue
        parts = rel.split(os.sep)
        layer = None
        if parts[:3] == ["lib", "include", "cmtm"] and len(parts) > 4:
            layer = parts[3]
        elif parts[:2] == ["lib", "src"] and len(parts) > 3:
            layer = parts[2]
        for number, line in enumerate(lines, 1):
            for ref in THEORY_REF.finditer(line):
                for s in re.findall(SECTION, ref.group(1)):
                    if s not in sections:
                        findings.append(f"{rel}:{number}: docs/theory.md has no section {s} ('{ref.group(0)}')")
            for ref in ISSUE_REF.finditer(line):
                findings.append(f"{rel}:{number}: cites an issue number ('{ref.group(0)}'); say what it was instead")
            if layer is not None:
                m = INCLUDE.match(line)
                if m and m.group(1) in allowed and m.group(1) != layer:
                    if layer not in allowed:
                        findings.append(f"{rel}:{number}: folder '{layer}' is not in the layer table of docs/architecture.md")
                    elif m.group(1) not in allowed[layer]:
                        findings.append(f"{rel}:{number}: layer '{layer}' includes '{m.group(1)}/', which its row of "
                                        f"docs/architecture.md does not allow (uses: {', '.join(sorted(allowed[layer])) or 'none'})")
    for f in findings:
        print(f)
    print(f"check_docs: {len(findings)} finding(s) in {root}")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
