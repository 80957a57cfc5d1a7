#!/usr/bin/env python3
"""Checks that the repository holds no diary: no dates and no commit hashes.

The story of a change lives in git history and the issue notes; sources and
docs state the rule and its reason (docs/README.md). Checked:
  - no date of the form YYYY-MM-DD and no commit hash in any source file under
    common/, car_agent/, parking_server/, simulator/;
  - no date in README.md, the per-part READMEs and docs/ (commit hashes are
    allowed in docs/performance.md only, which names the commit each table
    was measured on);
  - README.md, the entry point, is at most 250 lines.
Exits 1 listing every finding, 0 when there is none.
"""
import argparse
import os
import re
import sys

SOURCE_DIRS = ["common", "car_agent", "parking_server", "simulator"]
SOURCE_EXTENSIONS = (".hpp", ".cpp", ".h", ".proto", ".idl", ".py", ".sh", ".txt", ".cmake")
DATE = re.compile(r"\b(19|20)\d\d-(0[1-9]|1[0-2])-(0[1-9]|[12]\d|3[01])\b")
# 7 to 40 hex digits with at least one letter and one digit, not a 0x literal
# nor part of a longer word (a hash as git prints it).
HASH = re.compile(r"(?<![0-9A-Za-z_x])(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}(?![0-9A-Za-z_])")
README_MAX_LINES = 250


def files_under(root, directory, extensions):
    for base, dirs, files in os.walk(os.path.join(root, directory)):
        dirs[:] = [d for d in dirs if not d.startswith(("build", "."))]
        for f in sorted(files):
            if f.endswith(extensions):
                yield os.path.join(base, f)


def findings(path, root, check_hashes):
    rel = os.path.relpath(path, root)
    out = []
    with open(path, encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, 1):
            for m in DATE.finditer(line):
                out.append(f"{rel}:{number}: a date ({m.group(0)}): state the rule, not when it was learnt")
            if check_hashes:
                for m in HASH.finditer(line):
                    out.append(f"{rel}:{number}: a commit hash? ({m.group(0)}): git history keeps them")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source-root",
                    default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    root = os.path.abspath(ap.parse_args().source_root)
    problems = []
    for d in SOURCE_DIRS:
        for path in files_under(root, d, SOURCE_EXTENSIONS):
            problems += findings(path, root, check_hashes=True)
    docs = [os.path.join(root, "README.md")]
    docs += [os.path.join(root, d, "README.md") for d in sorted(os.listdir(root))
             if os.path.isfile(os.path.join(root, d, "README.md"))]
    docs += list(files_under(root, "docs", (".md",)))
    for path in sorted(set(docs)):
        if os.path.exists(path):
            problems += findings(path, root, check_hashes=os.path.basename(path) != "performance.md")
    with open(os.path.join(root, "README.md"), encoding="utf-8") as f:
        lines = sum(1 for _ in f)
    if lines > README_MAX_LINES:
        problems.append(f"README.md: {lines} lines; the entry point holds at most {README_MAX_LINES} "
                        "(the rest belongs in docs/ or a part's README)")
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} finding(s)")
        return 1
    print("no dates, no commit hashes, README.md within its length")
    return 0


if __name__ == "__main__":
    sys.exit(main())
