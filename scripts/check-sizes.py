#!/usr/bin/env python3
"""Files in sim/ over MAX_LINES lines and function bodies over MAX_FN lines (a brace-matching
heuristic: a '{' ending a line that opens a function or method at namespace or class level).

Usage: scripts/check-sizes.py [--max-lines 450] [--max-fn 80] [DIR ...]   (exit 1 when any)"""
import argparse
import pathlib
import re
import sys

def functions(text):
    """(name, first line, length) of each function body in a C++ source."""
    lines = text.split('\n')
    depth, out, start, name, fn_depth = 0, [], None, None, None
    sig = re.compile(r'^\s*[\w:<>,~*&\s\[\]]*?([\w:~]+)\s*\([^;]*\)\s*(const)?\s*(noexcept)?'
                     r'\s*(override)?\s*(->\s*[\w:<>]+)?\s*(:.*)?\{\s*$')
    for i, line in enumerate(lines):
        code = re.sub(r'//.*', '', line)
        code = re.sub(r'"([^"\\]|\\.)*"', '""', code)
        if start is None:
            m = sig.match(code)
            if m and not re.match(r'^\s*(if|for|while|switch|catch|return|else)\b', code):
                start, name, fn_depth = i, m.group(1), depth
        depth += code.count('{') - code.count('}')
        if start is not None and depth <= fn_depth:
            out.append((name, start + 1, i - start + 1))
            start = None
    return out

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--max-lines', type=int, default=450)
    ap.add_argument('--max-fn', type=int, default=80)
    ap.add_argument('dirs', nargs='*', default=['sim'])
    a = ap.parse_args()
    bad = 0
    for d in a.dirs:
        for p in sorted(pathlib.Path(d).rglob('*.[ch]pp')):
            text = p.read_text()
            n = text.count('\n')
            if n > a.max_lines:
                print(f'{p}: {n} lines (max {a.max_lines})')
                bad += 1
            for name, line, length in functions(text):
                if length > a.max_fn:
                    print(f'{p}:{line}: {name} is {length} lines (max {a.max_fn})')
                    bad += 1
    return 1 if bad else 0

if __name__ == '__main__':
    sys.exit(main())
