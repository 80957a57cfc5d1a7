#!/usr/bin/env python3
"""Checks the parameter tables of the per-part READMEs against the code.

A README documents its part's parameters in tables of two kinds (docs/README.md,
"Parameter tables"):

  ### Flags of `PROGRAM`            a program's command line: rows `--name VALUE`,
  | flag | default | meaning |       default (`—`: none); checked against
                                     `PROGRAM --help`
  ### `StructConfig`                a configuration struct: rows `field`, default,
  | field | default | unit | meaning |  unit; checked against the struct's
                                     declaration in the part's headers

Every `*Config` struct declared in a part's headers and every program of the
part that prints a `usage:` help must have its table; every row must name a
real field or flag, and every default must equal the code's. Exits 1 listing
each difference, 0 when the tables and the code agree.
"""
import argparse
import math
import os
import re
import subprocess
import sys

PARTS = {
    "common": ["common"],
    "parking_server": ["parking_server"],
    "car_agent": ["car_agent"],
    "simulator": ["simulator"],
    "deploy": ["deploy"],
    "bench": ["bench"],
    "tools": ["tools"],
}
NO_DEFAULT = {"", "—", "-", "none"}


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


def headers_of(root, part_dirs):
    for d in part_dirs:
        for base, dirs, files in os.walk(os.path.join(root, d)):
            dirs[:] = [x for x in dirs if x not in ("build", "CMakeFiles")]
            for f in files:
                if f.endswith(".hpp"):
                    yield os.path.join(base, f)


def struct_bodies(path):
    """{name: body} of the structs declared in a header."""
    text = strip_comments(open(path, encoding="utf-8").read())
    out = {}
    for m in re.finditer(r"\bstruct\s+(\w+)\s*(?::[^{;]*)?\{", text):
        depth, i = 1, m.end()
        while depth and i < len(text):
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        out[m.group(1)] = text[m.end():i - 1]
    return out


def split_top(body, sep):
    """Splits at `sep` outside (), {}, <> and []."""
    parts, depth, cur = [], 0, ""
    for ch in body:
        if ch in "({<[":
            depth += 1
        elif ch in ")}>]":
            depth -= 1
        if ch == sep and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    return parts


def fields_of(body):
    """[(name, default or None)] of a struct's data members."""
    fields = []
    # Nested types and member functions (a body in braces) are no data members.
    body = re.sub(r"\b(struct|enum class|enum|class)\s+\w+[^;{]*\{[^{}]*\}\s*;", ";", body)
    body = re.sub(r"\)\s*(const\s*)?(noexcept\s*)?\{[^{}]*\}", ");", body)
    for decl in split_top(body, ";"):
        decl = " ".join(decl.split())
        if not decl or decl.startswith(("static ", "using ", "friend ", "template", "public:", "private:")):
            continue
        decl = re.sub(r"^(public|private|protected):\s*", "", decl)
        m = re.match(r"^(?P<head>.*?\b(?P<name>\w+))\s*(?:=\s*(?P<eq>.+)|\{(?P<br>.*)\})?$", decl)
        if not m or "(" in m.group("head") or " " not in m.group("head").strip():
            continue
        default = m.group("eq") if m.group("eq") is not None else m.group("br")
        fields.append((m.group("name"), default.strip() if default is not None else None))
    return fields


def number(text):
    """The value of a numeric C++ or table expression, or None."""
    t = text.strip().strip("`").replace("M_PI", str(math.pi)).replace("std::", "")
    t = re.sub(r"(?<=[0-9.])[fFuUlL]+\b", "", t)
    t = t.replace("'", "").replace(",", "") if re.fullmatch(r"[0-9,']+(\.[0-9]+)?", t) else t
    t = t.replace("×", "*").replace("−", "-")
    if not re.fullmatch(r"[0-9eE.+\-*/() ]+", t) or not re.search(r"[0-9]", t):
        return None
    try:
        return float(eval(t, {"__builtins__": {}}, {}))  # digits and operators only (checked above)
    except (SyntaxError, ZeroDivisionError, TypeError):
        return None


def same_default(code, doc):
    doc = doc.strip().strip("`").strip()
    if code is None or code.strip() in ("", "{}"):
        return doc in NO_DEFAULT or doc.startswith("see ") or doc == "{}"
    a, b = number(code), number(doc)
    if a is not None and b is not None:
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    norm = lambda s: re.sub(r"\s+", "", s.strip().strip("`").strip('"')).split("::")[-1]
    return norm(code) == norm(doc)


def tables(readme):
    """[(heading, [row cells])] of the tables under each ### heading."""
    out, heading, rows = [], None, None
    for line in open(readme, encoding="utf-8").read().splitlines():
        if line.startswith("#"):
            if heading and rows:
                out.append((heading, rows))
            heading, rows = (line.lstrip("#").strip() if line.startswith("### ") else None), []
        elif heading is not None and line.startswith("|"):
            cells = [c.strip() for c in split_top(line.strip().strip("|"), "|")]
            if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                rows.append(cells)
    if heading and rows:
        out.append((heading, rows))
    return out


def help_flags(command, root, build):
    """{flag: default or None} from a program's --help (up to a second usage:)."""
    argv = command.split()
    exe = argv[0]
    if "/" in exe:
        exe = os.path.join(root, exe)
    else:
        found = [os.path.join(b, f) for b, _, fs in os.walk(build) for f in fs
                 if f == exe and "CMakeFiles" not in b and os.access(os.path.join(b, f), os.X_OK)]
        if not found:
            return None
        exe = found[0]
    env = dict(os.environ, AVP_SKIP_DEPS="1", AVP_BUILD_DIR=build)
    text = subprocess.run([exe] + argv[1:] + ["--help"], capture_output=True, text=True, env=env,
                          timeout=120).stdout
    flags, usages = {}, 0
    for line in text.splitlines():
        if line.startswith("usage:"):
            usages += 1
            if usages > 1:
                break
        m = re.match(r"^\s{2,}(--[a-z0-9][a-z0-9-]*)(?:[ =]\S+)?\s+(.*)$", line)
        if m and m.group(1) != "--help":
            d = re.search(r"\(default:? ([^)]*)\)", m.group(2))
            flags[m.group(1)] = d.group(1).strip().replace(root + "/", "") if d else None
    return flags


def programs_of(root, part_dirs):
    names = []
    for d in part_dirs:
        for base, dirs, files in os.walk(os.path.join(root, d)):
            if "CMakeLists.txt" in files:
                text = open(os.path.join(base, "CMakeLists.txt"), encoding="utf-8").read()
                names += re.findall(r"add_executable\(\s*(\w+)", text)
    return names


def check_part(part, root, build):
    readme = os.path.join(root, part, "README.md")
    problems = []
    if not os.path.exists(readme):
        return [f"{part}/README.md: missing"]
    structs = {}
    for h in headers_of(root, PARTS[part]):
        for name, body in struct_bodies(h).items():
            structs.setdefault(name, (h, body))
    documented = set()
    for heading, rows in tables(readme):
        where = f"{part}/README.md, '{heading}'"
        flags = re.fullmatch(r"Flags of `([^`]+)`", heading)
        struct = re.fullmatch(r"`(\w+)`.*", heading)
        if flags:
            documented.add(flags.group(1).split()[0].split("/")[-1])
            code = help_flags(flags.group(1), root, build)
            if code is None:
                problems.append(f"{where}: no program '{flags.group(1)}' in the build")
                continue
            doc = {}
            for cells in rows[1:]:
                m = re.match(r"`?(--[a-z0-9-]+)", cells[0])
                if m:
                    doc[m.group(1)] = cells[1] if len(cells) > 1 else ""
            for f in sorted(set(code) - set(doc)):
                problems.append(f"{where}: {f} is in --help but not in the table")
            for f in sorted(set(doc) - set(code)):
                problems.append(f"{where}: {f} is in the table but not in --help")
            for f in sorted(set(doc) & set(code)):
                d = doc[f].strip("`").strip()
                c = code[f]
                if (c is None and d not in NO_DEFAULT) or (c is not None and not same_default(c, d)):
                    problems.append(f"{where}: {f}: the table says '{d}', --help '{c}'")
        elif struct and rows and rows[0][0].lower() == "field":
            name = struct.group(1)
            documented.add(name)
            if name not in structs:
                problems.append(f"{where}: no struct {name} in {part}'s headers")
                continue
            path, body = structs[name]
            code = dict(fields_of(body))
            doc = {}
            for cells in rows[1:]:
                m = re.match(r"`?(\w+)`?", cells[0])
                if m:
                    doc[m.group(1)] = cells[1] if len(cells) > 1 else ""
            rel = os.path.relpath(path, root)
            for f in sorted(set(code) - set(doc)):
                problems.append(f"{where}: {name}::{f} ({rel}) is not in the table")
            for f in sorted(set(doc) - set(code)):
                problems.append(f"{where}: {name} has no field {f} ({rel})")
            for f in sorted(set(doc) & set(code)):
                if not same_default(code[f], doc[f]):
                    problems.append(f"{where}: {name}::{f}: the table says '{doc[f]}', the code '{code[f]}'")
    for name, (path, _) in sorted(structs.items()):
        if name.endswith("Config") and name not in documented:
            problems.append(f"{part}/README.md: {name} ({os.path.relpath(path, root)}) has no parameter table")
    for prog in programs_of(root, PARTS[part]):
        if prog in documented:
            continue
        code = help_flags(prog, root, build)
        if code is not None and code:
            problems.append(f"{part}/README.md: the program {prog} has no 'Flags of `{prog}`' table")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source-root", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    ap.add_argument("--build-dir", required=True)
    ap.add_argument("parts", nargs="*", default=sorted(PARTS), help="parts to check (default: all)")
    a = ap.parse_args()
    root, build = os.path.abspath(a.source_root), os.path.abspath(a.build_dir)
    problems = []
    for part in a.parts:
        if part not in PARTS:
            ap.error(f"unknown part '{part}' (one of {', '.join(sorted(PARTS))})")
        problems += check_part(part, root, build)
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} difference(s) between the parameter tables and the code")
        return 1
    print(f"parameter tables of {', '.join(a.parts)} agree with the code")
    return 0


if __name__ == "__main__":
    sys.exit(main())
