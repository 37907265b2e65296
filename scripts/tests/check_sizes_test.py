#!/usr/bin/env python3
"""The size check (scripts/check-sizes.py) on a fixture whose functions are known: multi-line
signatures, a brace on its own line, a constructor's initialiser list with brace initialisers,
templates, operators, braces inside comments and literals (raw strings too), a namespace-level
lambda (not a function); then the limits themselves on a generated file. Exit 1 on a mismatch."""
import importlib.util
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
SCRIPT = HERE.parent / 'check-sizes.py'
spec = importlib.util.spec_from_file_location('check_sizes', SCRIPT)
cs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cs)

# (name, first line, length): the fixture's functions as check-sizes.py must see them.
EXPECTED = [
    ('oneLine', 14, 6),
    ('multiLine', 22, 6),
    ('templated', 35, 8),
    ('Widget', 45, 5),
    ('operator()', 50, 1),
    ('operator==', 51, 3),
    ('trailing', 60, 6),
]


def run(args):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)


def main():
    failures = []
    got = cs.functions((HERE / 'check_sizes_fixture.cpp').read_text())
    if got != EXPECTED:
        failures.append(f'fixture functions: got {got}, expected {EXPECTED}')
    with tempfile.TemporaryDirectory() as d:
        src = pathlib.Path(d) / 'long.cpp'
        body = ''.join(f'  x += {i};\n' for i in range(80))
        # 84 lines: a signature over two lines, 80 statements, a return, the closing brace.
        src.write_text(f'int longOne(int x,\n            int y) {{\n{body}  return x + y;\n}}\n')
        r = run(['--max-fn', '80', str(src)])
        if r.returncode != 1 or 'longOne is 84 lines (max 80)' not in r.stdout:
            failures.append(f'long function: rc {r.returncode}, output {r.stdout!r}')
        r = run(['--max-fn', '84', str(src)])
        if r.returncode != 0 or r.stdout:
            failures.append(f'at the limit: rc {r.returncode}, output {r.stdout!r}')
        r = run(['--max-lines', '83', '--max-fn', '100', str(src)])
        if r.returncode != 1 or '84 lines (max 83)' not in r.stdout:
            failures.append(f'long file: rc {r.returncode}, output {r.stdout!r}')
    for f in failures:
        print('FAIL', f)
    print('check-sizes.py: fixture', 'FAILED' if failures else 'passed')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
