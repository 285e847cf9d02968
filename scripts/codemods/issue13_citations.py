#!/usr/bin/env python3
"""Issue 13: comments cite this repository's docs, not notes outside it. Rewrites citations of
the seed errata (now docs/filter.md#correction-N) and of the HAL fact sheet (now the sections of
docs/hal.md) in every source, CMake and script file. Idempotent.

    scripts/codemods/issue13_citations.py
"""
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]
HAL = {"1": "docs/hal.md#layers", "2": "docs/hal.md#register-facts", "3": "docs/hal.md#linux-bus-apis",
       "4": "docs/hal.md#testing-sources", "5": "docs/hal.md#real-time-facts"}


def corr(nums):
    ns = re.findall(r"\d+", nums)
    if "-" in nums and len(ns) == 2:
        ns = [str(i) for i in range(int(ns[0]), int(ns[1]) + 1)]
    return "docs/filter.md#correction-" + ", #correction-".join(ns)


RULES = [
    (re.compile(r'\.\./shared/notes/seed-errata\.md, "State layout"'), lambda m: "docs/filter.md#state"),
    (re.compile(r"(?:\.\./shared/notes/)?seed-errata\.md(?:(?: item| items)? ((?:\d+(?:, | and |-)?)+\d*))?"),
     lambda m: corr(m.group(1)) if m.group(1) else "docs/filter.md#corrections-to-the-seed"),
    (re.compile(r"(?:the seed's |seed )?errata(?: item| items)? ((?:\d+(?:, | and |-)?)+\d*)"), lambda m: corr(m.group(1))),
    (re.compile(r"(?:\.\./shared/notes/)?hal-facts(?:\.md)? §(\d)"), lambda m: HAL[m.group(1)]),
    (re.compile(r", §(\d)\)"), lambda m: ", " + HAL[m.group(1)] + ")"),
    (re.compile(r"\.\./shared/notes/hal-facts\.md"), lambda m: "docs/hal.md"),
]


def main():
    changed = 0
    for p in ROOT.rglob("*"):
        rel = p.relative_to(ROOT)
        if rel.parts[0] in ("build", ".git", "docs") or p.name == pathlib.Path(__file__).name or not p.is_file():
            continue
        if p.suffix not in (".cpp", ".hpp", ".txt", ".cmake", ".sh", ".py", ".toml") :
            continue
        s = p.read_text()
        t = s
        for pat, fn in RULES:
            t = pat.sub(fn, t)
        if t != s:
            p.write_text(t)
            changed += 1
    print(f"issue13_citations.py: {changed} files rewritten")


if __name__ == "__main__":
    main()
