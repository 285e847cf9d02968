#!/usr/bin/env python3
"""Issue 13, item 4: one result type (jt::Status / jt::Result<T>, core/result.hpp).

Re-runnable codemod for a tree that still has the three old conventions (e.g. main after
merging other branches, before this one's result commit):

  scripts/codemods/issue13_result.py [--build build/release] [--jobs 2] [--from wt-result]

1. collect: marks the old members [[deprecated("jtcodemod")]] (jt::Status::ok / ::message
   fields, jt::Result<T>::value field, app::Result<T>::error()) and [[nodiscard]] on the old
   hal::Status / app::Result, compiles every translation unit of BUILD's compile database with
   -fsyntax-only and records where the compiler says each member is used (file:line:column,
   exact also inside macros and templates). The markers are removed again.
2. rewrites those uses: `.ok` -> `.ok()`, `.message` -> `.message()`, `.value` -> `.value()`,
   `.error()` -> `.message()`.
3. text rules (unambiguous): `app::Error{X}` -> `Status::failure(X)`, `Unit{}` and
   `[hal::|app::]ok_status()` -> `Status::success()`, `Result<Unit>` -> `Status`.
4. takes the new files (core result.hpp / result.cpp, the re-exporting hal/status.hpp and
   app/status.hpp) from git revision FROM unless --no-files, and removes hal/src/status.cpp.
Prints the ignored-result sites the new [[nodiscard]] reports (to fix by hand).
"""
import argparse
import collections
import concurrent.futures
import json
import os
import re
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORE_RESULT = "core/include/jumptrack/core/result.hpp"
HAL_STATUS = "hal/include/jumptrack/hal/status.hpp"
APP_STATUS = "firmware/include/jumptrack/app/status.hpp"  # removed after the replay: core/result.hpp
# where --from (made before the layout move) has a file that moved since
FROM_PATH = {}
# (file, old text, marked text)
MARKERS = [
    (CORE_RESULT, "  bool ok = true;", '  [[deprecated("jtcodemod")]] bool ok = true;'),
    (CORE_RESULT, "  std::string message;", '  [[deprecated("jtcodemod")]] std::string message;'),
    (CORE_RESULT, "  T value{};", '  [[deprecated("jtcodemod")]] T value{};'),
    (CORE_RESULT, "explicit operator bool() const { return ok; }",
     "explicit operator bool() const { return this->Status::ok; }"),
    (APP_STATUS, "  const std::string& error() const",
     '  [[deprecated("jtcodemod")]] const std::string& error() const'),
    (APP_STATUS, "template <typename T> class Result {",
     "template <typename T> class [[nodiscard]] Result {"),
    (HAL_STATUS, "struct Status {", "struct [[nodiscard]] Status {"),
]
# Taken whole from --from. The CMake side (the jt_result target in core/CMakeLists.txt, jt_hal
# linking it instead of compiling hal/src/status.cpp, the install export) is merged by hand.
NEW_FILES = [CORE_RESULT, "core/src/result.cpp", HAL_STATUS, APP_STATUS]
OLD_FILES = ["hal/src/status.cpp"]
WARN_RE = re.compile(r"^(/[^:]+):(\d+):(\d+): warning: '?[‘']?([^’']*)[’']? is deprecated: jtcodemod")
NODISCARD_RE = re.compile(r"^(/[^:]+):(\d+):(\d+): warning: ignoring (returned value|return value)")


def rel(p):
    return os.path.relpath(os.path.realpath(p), ROOT)


def compile_commands(build):
    out = subprocess.run(["ninja", "-C", build, "-t", "compdb"], check=True,
                         capture_output=True, text=True).stdout
    cmds = []
    for e in json.loads(out):
        f = os.path.realpath(os.path.join(e["directory"], e["file"]))
        if not f.startswith(ROOT + os.sep) or not f.endswith(".cpp") or " -c " not in e["command"]:
            continue
        args = shlex.split(e["command"])
        if os.path.basename(args[0]) == "ccache":
            args = args[1:]
        keep, skip = [], False
        for a in args:
            if skip:
                skip = False
                continue
            if a in ("-MT", "-MF", "-o"):
                skip = True
                continue
            if a in ("-MD", "-c", "-Werror") or a.startswith("-Werror="):
                continue
            keep.append(a)
        keep += ["-fsyntax-only", "-Wno-error", "-fdiagnostics-column-unit=byte",
                 "-fno-diagnostics-show-caret", "-fdiagnostics-plain-output"]
        cmds.append((e["directory"], keep, rel(f)))
    return cmds


def run_one(job):
    d, args, _ = job
    r = subprocess.run(args, cwd=d, capture_output=True, text=True)
    return r.returncode, r.stderr


def collect(build, jobs):
    saved = {}
    try:
        for f, old, new in MARKERS:
            p = os.path.join(ROOT, f)
            text = saved.setdefault(f, open(p, encoding="utf-8").read())
            cur = open(p, encoding="utf-8").read()
            if old not in cur:
                sys.exit(f"{f}: '{old}' not found: is this tree already converted?")
            open(p, "w", encoding="utf-8").write(cur.replace(old, new, 1))
        sites, ignored, failed = set(), set(), []
        cmds = compile_commands(build)
        with concurrent.futures.ThreadPoolExecutor(jobs) as ex:
            for (d, args, f), (rc, err) in zip(cmds, ex.map(run_one, cmds)):
                if rc != 0:
                    failed.append((f, err[:2000]))
                for line in err.splitlines():
                    m = WARN_RE.match(line)
                    if m:
                        member = m.group(4).rsplit("::", 1)[-1]
                        sites.add((rel(m.group(1)), int(m.group(2)), int(m.group(3)), member))
                    m = NODISCARD_RE.match(line)
                    if m:
                        ignored.add((rel(m.group(1)), int(m.group(2)), int(m.group(3))))
        for f, e in failed:
            print("compile failed (sites there are missing):", f, e, file=sys.stderr)
        return sites, ignored
    finally:
        for f, text in saved.items():
            open(os.path.join(ROOT, f), "w", encoding="utf-8").write(text)


def rewrite_sites(sites):
    by_file = collections.defaultdict(list)
    for f, line, col, member in sites:
        if f in (CORE_RESULT, APP_STATUS):
            continue  # replaced as a whole
        by_file[f].append((line, col, member))
    for f, items in by_file.items():
        p = os.path.join(ROOT, f)
        lines = open(p, encoding="utf-8").read().split("\n")
        for line, col, member in sorted(set(items), reverse=True):
            s = lines[line - 1]
            i = col - 1
            if s.startswith("(", i) and s[:i].endswith("error"):
                i -= len("error")  # a call is reported at its '('
            m = re.match(r"(ok|message|value|error)\b\s*(\()?", s[i:])
            if not m:
                print(f"{f}:{line}:{col}: expected '{member}' here, left as is", file=sys.stderr)
                continue
            name, j = m.group(1), i + len(m.group(1))
            if name == "error" and m.group(2):
                lines[line - 1] = s[:i] + "message" + s[j:]
            elif name != "error" and not m.group(2):  # not yet a call (re-runs are no-ops)
                lines[line - 1] = s[:i] + name + "()" + s[j:]
        open(p, "w", encoding="utf-8").write("\n".join(lines))


def matching_brace(text, i):
    """Index of the '}' that closes the '{' at i (ignores braces in strings)."""
    depth, k, n = 0, i, len(text)
    while k < n:
        c = text[k]
        if c == '"':
            k += 1
            while text[k] != '"':
                k += 2 if text[k] == "\\" else 1
        elif c == "'":
            k += 1
            while text[k] != "'":
                k += 2 if text[k] == "\\" else 1
        elif c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                return k
        k += 1
    raise ValueError("unbalanced")


def text_rules(text):
    out, pos = [], 0
    for m in re.finditer(r"(?<![\w:])(?:app::)?Error\{", text):
        if m.start() < pos:
            continue
        close = matching_brace(text, m.end() - 1)
        out.append(text[pos:m.start()] + "Status::failure(" + text[m.end():close] + ")")
        pos = close + 1
    text = "".join(out) + text[pos:]
    text = re.sub(r"\bjt::(?:hal|app)::ok_status\(\)", "jt::Status::success()", text)
    text = re.sub(r"(?<![\w:])(?:hal|app)::ok_status\(\)", "Status::success()", text)
    text = re.sub(r"(?<![\w:])ok_status\(\)", "Status::success()", text)
    text = re.sub(r"(?<![\w:])(?:app::)?Unit\{\}", "Status::success()", text)
    text = re.sub(r"(?<![\w:])(?:app::)?Result<Unit>", "Status", text)
    return text


def source_files():
    for d, dirs, names in os.walk(ROOT):
        dirs[:] = [x for x in dirs if not x.startswith(("build", ".git"))]
        for f in names:
            if f.endswith((".cpp", ".hpp")):
                yield os.path.join(d, f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build/release")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--from", dest="rev", default="wt-result")
    ap.add_argument("--no-files", action="store_true")
    ap.add_argument("--sites", help="write / read the collected sites here (JSON)")
    a = ap.parse_args()
    build = os.path.join(ROOT, a.build)
    if a.sites and os.path.exists(a.sites):
        data = json.load(open(a.sites))
        sites = {tuple(x) for x in data["sites"]}
        ignored = {tuple(x) for x in data["ignored"]}
    else:
        sites, ignored = collect(build, a.jobs)
        if a.sites:
            json.dump({"sites": sorted(sites), "ignored": sorted(ignored)}, open(a.sites, "w"))
    print(f"{len(sites)} member uses to rewrite", file=sys.stderr)
    rewrite_sites(sites)
    for p in source_files():
        r = rel(p)
        if r in NEW_FILES or r.startswith("scripts/"):
            continue
        old = open(p, encoding="utf-8").read()
        new = text_rules(old)
        if new != old:
            open(p, "w", encoding="utf-8").write(new)
    if not a.no_files:
        for f in NEW_FILES:
            blob = subprocess.run(["git", "-C", ROOT, "show", f"{a.rev}:{FROM_PATH.get(f, f)}"], check=True,
                                  capture_output=True, text=True).stdout
            os.makedirs(os.path.dirname(os.path.join(ROOT, f)), exist_ok=True)
            open(os.path.join(ROOT, f), "w", encoding="utf-8").write(blob)
        for f in OLD_FILES:
            if os.path.exists(os.path.join(ROOT, f)):
                subprocess.run(["git", "-C", ROOT, "rm", "-q", f], check=True)
    for f, line, col in sorted(ignored):
        print(f"{f}:{line}:{col}: a Status / Result is ignored ([[nodiscard]])")


if __name__ == "__main__":
    main()
