#!/usr/bin/env python3
"""Issue 13, item 4: one set of physical constants (core/include/jumptrack/core/constants.hpp).

Re-runnable codemod (idempotent): removes every local definition of g, pi and deg<->rad,
replaces their uses and the bare literals (outside comments and strings) by the constants of
jumptrack/core/constants.hpp and adds that include where a file needs it.

  scripts/codemods/issue13_constants.py [FILE_OR_DIR ...]   (default: the whole tree)

Bit-identical: every replaced definition has the same literal and the same expression as its
replacement (kDegToRad = kPi / 180.0 with kPi the same literal, float variants in float).
A product such as `2000.0 * 3.14159265358979323846 / 180.0` keeps its evaluation order
(only the literal becomes kPi).
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HEADER = "core/include/jumptrack/core/constants.hpp"
INCLUDE = '#include "jumptrack/core/constants.hpp"'
SKIP_DIRS = {"build", ".git"}

PI = r"3\.14159265358979(?:323846)?"
# Local names -> the canonical name (double); float definitions map to the F variant.
ALIASES = {
    "kG": "kStandardGravity_mps2",
    "kG_mps2": "kStandardGravity_mps2",
    "kStandardGravityMps2": "kStandardGravity_mps2",
    "kStandardGravity_mps2": "kStandardGravity_mps2",
    "kPi": "kPi",
    "kDeg": "kDegToRad",
    "kDegToRad": "kDegToRad",
    "kRadToDeg": "kRadToDeg",
}
FLOAT_NAME = {"kStandardGravity_mps2": "kStandardGravityF_mps2", "kPi": "kPiF",
              "kDegToRad": "kDegToRadF", "kRadToDeg": "kRadToDegF"}
# Right-hand sides a definition may have (after whitespace removal) for it to be removed.
KNOWN_RHS = {
    "kStandardGravity_mps2": {"9.80665", "9.80665f"},
    "kPi": {"3.14159265358979323846", "3.14159265358979323846f"},
    "kDegToRad": {"3.14159265358979323846/180.0", "3.14159265358979323846f/180.0f",
                  "kPi/180.0"},
    "kRadToDeg": {"180.0/3.14159265358979323846", "180.0/kPi"},
}
DEF_RE = re.compile(
    r"^[ \t]*(?:inline[ \t]+)?(?:static[ \t]+)?(?:constexpr|const)[ \t]+(float|double)[ \t]+"
    r"(" + "|".join(ALIASES) + r")[ \t]*=[ \t]*([^;]+);[^\n]*\n", re.M)
USED_RE = re.compile(r"\b(kStandardGravity(?:F)?_mps2|kPiF?|kDegToRadF?|kRadToDegF?)\b")


def split_code(text):
    """Yields (is_code, chunk): comments, string and char literals are not code."""
    i, n, start = 0, len(text), 0
    while i < n:
        c = text[i]
        if text.startswith("//", i) or text.startswith("/*", i):
            if start < i:
                yield True, text[start:i]
            end = text.find("\n", i) if text[i + 1] == "/" else text.find("*/", i) + 2
            end = n if end in (-1, 1) else end
            yield False, text[i:end]
            i = start = end
        elif c in "\"'":
            if c == "'" and i > 0 and (text[i - 1].isalnum()):  # digit separator
                i += 1
                continue
            if start < i:
                yield True, text[start:i]
            j = i + 1
            if c == '"' and i > 0 and text[i - 1] == "R":  # raw string R"(...)"
                delim = text[j:text.find("(", j)]
                j = text.find(")" + delim + '"', j) + len(delim) + 2
            else:
                while j < n and text[j] != c:
                    j += 2 if text[j] == "\\" else 1
                j += 1
            yield False, text[i:j]
            i = start = j
        else:
            i += 1
    if start < n:
        yield True, text[start:]


def qualify(text):
    """Unqualified names resolve to jt:: inside `namespace jt...` or after `using namespace jt;`."""
    return not (re.search(r"^namespace jt\b", text, re.M) or
                re.search(r"using namespace jt;", text))


def transform(path, text):
    if path.endswith(HEADER):
        return text
    renames = {}  # local name -> canonical name for this file

    def drop(m):
        kind, name, rhs = m.group(1), m.group(2), re.sub(r"\s+", "", m.group(3))
        canon = ALIASES[name]
        if rhs not in KNOWN_RHS[canon] and not (name in ("kDeg",) and rhs == "kPi/180.0"):
            return m.group(0)  # something else under a familiar name: leave it
        renames[name] = FLOAT_NAME[canon] if kind == "float" else canon
        return ""

    text = DEF_RE.sub(drop, text)
    # `using jt::sim::test::kPi;` of a definition removed from a shared test header.
    text = re.sub(r"^using (?:jt::)?[\w:]*::(?:kDeg|kPi|kG|kG_mps2|kStandardGravityMps2);[^\n]*\n",
                  "", text, flags=re.M)
    # `test::kDeg` of a definition removed from a shared test header.
    for local in ("kDeg", "kPi", "kG"):
        text = re.sub(r"\b(?:jt::)?(?:\w+::)*test::" + local + r"\b", "jt::" + ALIASES[local], text)
    prefix = "jt::" if qualify(text) else ""
    out = []
    for is_code, chunk in split_code(text):
        if is_code:
            for local, canon in renames.items():
                chunk = re.sub(r"(?<![\w:])" + local + r"\b", prefix + canon, chunk)
            # Names defined in a shared header (hal_test_util.hpp, sim_test_support.hpp,
            # import_internal.hpp, host_sim/motion.hpp) and used in other files: always the
            # double constant, qualified where jt:: is not in scope.
            for local in ("kG", "kG_mps2", "kStandardGravityMps2", "kDeg", "kPi",
                          "kStandardGravity_mps2", "kDegToRad", "kRadToDeg"):
                if local not in renames:
                    chunk = re.sub(r"(?<![\w:.])" + local + r"\b", prefix + ALIASES[local], chunk)
            chunk = re.sub(r"(?<![\w.])M_PI\b", prefix + "kPi", chunk)
            chunk = re.sub(r"(?<![\w.])9\.80665f(?![\w.])", prefix + "kStandardGravityF_mps2", chunk)
            chunk = re.sub(r"(?<![\w.])9\.80665(?![\w.])", prefix + "kStandardGravity_mps2", chunk)
            chunk = re.sub(r"(?<![\w.])" + PI + r"f(?![\w.])", prefix + "kPiF", chunk)
            chunk = re.sub(r"(?<![\w.])" + PI + r"(?![\w.])", prefix + "kPi", chunk)
            chunk = re.sub(r"(?<![\w.])3\.14159265(?![\w.])", prefix + "kPi", chunk)
        out.append(chunk)
    text = "".join(out)
    if prefix:
        text = re.sub(r"\bjt::jt::", "jt::", text)
    if INCLUDE not in text and any(is_code and USED_RE.search(c) for is_code, c in split_code(text)):
        incs = list(re.finditer(r'^#include "jumptrack/[^"]+"[^\n]*\n', text, re.M)) or \
            list(re.finditer(r"^#include [^\n]*\n", text, re.M))
        if incs:
            pos = incs[-1].end()
            text = text[:pos] + INCLUDE + "\n" + text[pos:]
        else:
            m = re.search(r"^#pragma once\n", text, re.M)
            pos = m.end() if m else 0
            text = text[:pos] + "\n" + INCLUDE + "\n" + text[pos:]
    return text


def files(args):
    for a in args or [ROOT]:
        if os.path.isfile(a):
            yield a
            continue
        for d, dirs, names in os.walk(a):
            dirs[:] = [x for x in dirs if x not in SKIP_DIRS and not x.startswith("build")]
            for f in names:
                if f.endswith((".cpp", ".hpp", ".h", ".cc")):
                    yield os.path.join(d, f)


def main():
    changed = 0
    for p in files(sys.argv[1:]):
        with open(p, encoding="utf-8") as f:
            old = f.read()
        new = transform(p, old)
        if new != old:
            with open(p, "w", encoding="utf-8") as f:
                f.write(new)
            changed += 1
            print("changed", os.path.relpath(p, ROOT))
    print(f"{changed} files changed", file=sys.stderr)


if __name__ == "__main__":
    main()
