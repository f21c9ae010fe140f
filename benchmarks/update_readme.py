#!/usr/bin/python3
"""Refreshes the generated tables of benchmarks/README.md: every block
<!-- BEGIN name --> ... <!-- END name --> is replaced by benchmarks/results/name.md, the full-mode
result, or when there is none yet by benchmarks/results/quick/name.md (each table's first line
names its mode). Blocks with neither file are left as they are, and named on stderr.
Usage: benchmarks/update_readme.py"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.abspath(__file__))
readme = os.path.join(ROOT, "README.md")
text = open(readme).read()
pat = re.compile(r"(<!-- BEGIN ([\w.-]+) -->\n)(.*?)(<!-- END \2 -->)", re.S)


def repl(m):
    path = os.path.join(ROOT, "results", m.group(2) + ".md")
    if not os.path.exists(path):
        path = os.path.join(ROOT, "results", "quick", m.group(2) + ".md")
    if not os.path.exists(path):
        print(f"update_readme: no {path}, block {m.group(2)} kept", file=sys.stderr)
        return m.group(0)
    body = open(path).read().rstrip() + "\n"
    return m.group(1) + body + m.group(4)


new, n = pat.subn(repl, text)
tmp = readme + ".tmp"
with open(tmp, "w") as f:
    f.write(new)
os.replace(tmp, readme)
print(f"update_readme: {n} blocks")
