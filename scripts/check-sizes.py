#!/usr/bin/env python3
"""Files over MAX_LINES lines and functions over MAX_FN lines in C++ sources (*.cpp, *.hpp).

A function is a brace block opened at namespace or class level whose head (the text since the
previous ';', '{' or '}') is a declarator: a name, a parenthesised parameter list, then only
qualifiers (const, noexcept, override, final, a trailing return type) or a constructor's member
initialiser list. The head may span any number of lines; a function's length runs from the first
line of its head (template line included) to its closing brace. Comments, string and character
literals (raw strings too) and preprocessor lines are blanked first, keeping line numbers.

Usage: scripts/check-sizes.py [--max-lines 450] [--max-fn 80] [DIR|FILE ...]   (exit 1 when any;
default sim and python/src)"""
import argparse
import pathlib
import re
import sys

CONTROL = {'if', 'for', 'while', 'switch', 'catch', 'return', 'else', 'do', 'sizeof', 'decltype',
           'alignof', 'static_assert', 'requires'}
QUALIFIERS = re.compile(r'^(\s*(const|noexcept(\s*\([^()]*\))?|override|final|mutable|&&?|'
                        r'->\s*[\w:<>,*&\s]+?|=\s*default|try))*\s*$')
ACCESS = re.compile(r'\b(public|private|protected)\s*:(?!:)')


def blank(text):
    """The text with comments, literals and preprocessor lines blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c in ' \t':
            out.append(c)
            i += 1
            continue
        if line_start and c == '#':  # a preprocessor line, with its continuations
            while i < n and text[i] != '\n':
                if text[i] == '\\' and i + 1 < n and text[i + 1] == '\n':
                    out.append(' \n')
                    i += 2
                    continue
                out.append(' ')
                i += 1
            continue
        line_start = c == '\n'
        if text.startswith('//', i):
            j = text.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i))
            i = j
        elif text.startswith('/*', i):
            j = text.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', ' ', text[i:j]))
            i = j
        elif c == 'R' and text.startswith('"', i + 1) and not (i and (text[i - 1].isalnum()
                                                                   or text[i - 1] == '_')):
            m = re.match(r'R"([^()\\\s]{0,16})\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(')' + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + re.sub(r'[^\n]', ' ', text[i + 2:j]))
            i = j
        elif c in '"\'':
            if c == "'" and i and text[i - 1].isalnum():  # a digit separator (1'000)
                out.append(' ')
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != '\n':
                j += 2 if text[j] == '\\' else 1
            j = min(j + 1, n)
            out.append(c + ' ' * (j - i - 2) + c if j - i >= 2 else ' ' * (j - i))
            i = j
        else:
            out.append(c)
            i += 1
    return ''.join(out)


def top_level(head):
    """The head without its template prefix, parenthesised groups and operator names: an '='
    left over makes it an initialisation (a lambda, an aggregate), not a function."""
    head = re.sub(r'operator\s*([=!<>+\-*/%^&|]*=|\(\))', 'operator', head)
    m = re.match(r'\s*template\s*<', head)
    if m:
        depth, k = 1, m.end()
        while k < len(head) and depth:
            depth += {'<': 1, '>': -1}.get(head[k], 0)
            k += 1
        head = head[k:]
    out, depth = [], 0
    for ch in head:
        if ch == '(':
            depth += 1
        elif ch == ')':
            depth -= 1
        elif depth == 0:
            out.append(ch)
    return ''.join(out).replace('= default', '')


def split_params(head):
    """(before, params, after) around the last top-level parenthesised group that directly
    follows a name, or None."""
    depth, close = 0, None
    for k in range(len(head) - 1, -1, -1):
        ch = head[k]
        if ch == ')':
            if depth == 0:
                close = k
            depth += 1
        elif ch == '(':
            depth -= 1
            if depth == 0:
                before = head[:k].rstrip()
                after = head[close + 1:]
                if re.search(r'(operator\s*(\(\)|[^\s\w(]+|\s\w[\w\s:<>*&]*)|[\w~>])$', before):
                    # A member initialiser list: the declarator is before its ':'.
                    if QUALIFIERS.match(after):
                        return before, head[k + 1:close], after
                    return None
                return None
        elif ch in '{};' and depth == 0:
            return None
    return None


def declarator(head):
    """The function name if this head opens a function body, else None."""
    head = ACCESS.sub(' ', head).strip()
    if not head or '=' in top_level(head):
        return None
    # A constructor's initialiser list: NAME(params) [qualifiers] : a(x), b{y}
    m = re.match(r'^(.*?\))\s*(noexcept)?\s*:(?!:)(.*)$', head, re.S)
    cand = m.group(1) if m and '(' in m.group(1) else head
    parts = split_params(cand)
    if not parts:
        return None
    before = parts[0]
    name = re.search(r'(operator\s*(\(\)|[^\s\w(]+|\s\w[\w\s:<>*&]*)|[\w:~]+)$', before)
    if not name:
        return None
    word = name.group(1).split('::')[-1]
    first = re.match(r'\s*(\w+)', before)
    if word in CONTROL or (first and first.group(1) in CONTROL):
        return None
    if re.match(r'\s*(namespace|class|struct|union|enum)\b', before):
        return None
    return name.group(1).strip()


def functions(text):
    """(name, first line, length) of each function body in a C++ source."""
    code = blank(text)
    line_of = [0] * (len(code) + 1)
    ln = 1
    for k, ch in enumerate(code):
        line_of[k] = ln
        if ch == '\n':
            ln += 1
    line_of[len(code)] = ln
    # Scopes: 'ns' (namespace, class, extern block) or 'body' (function or anything else).
    stack, out = [], []
    head_start = 0
    k, n = 0, len(code)
    while k < n:
        ch = code[k]
        if ch == ';':
            head_start = k + 1
        elif ch == '{':
            at_ns = all(s[0] == 'ns' for s in stack)
            head = code[head_start:k]
            kind = 'body'
            if at_ns:
                stripped = ACCESS.sub(' ', head).strip()
                init = re.match(r'^(.*?\))\s*(noexcept)?\s*:(?!:)(.*)$', stripped, re.S)
                if init and declarator(stripped) and re.search(r'[\w>]\s*$', init.group(3)):
                    # A brace initialiser inside a member initialiser list: skip over it.
                    depth = 0
                    while k < n:
                        depth += {'{': 1, '}': -1}.get(code[k], 0)
                        if depth == 0:
                            break
                        k += 1
                    k += 1
                    continue
                if re.search(r'\b(namespace|class|struct|union)\b[^()]*$', stripped) or \
                        re.match(r'^extern\s*""$', stripped):
                    kind = 'ns'
                else:
                    name = declarator(head)
                    if name:
                        first = head_start + len(head) - len(head.lstrip())
                        stack.append(('fn', name, line_of[first]))
                        head_start = k + 1
                        k += 1
                        continue
            stack.append((kind,))
            head_start = k + 1
        elif ch == '}':
            if stack:
                top = stack.pop()
                if top[0] == 'fn':
                    out.append((top[1], top[2], line_of[k] - top[2] + 1))
            head_start = k + 1
        k += 1
    return out


def sources(paths):
    for d in paths:
        p = pathlib.Path(d)
        if p.is_file():
            yield p
        else:
            yield from sorted(q for q in p.rglob('*') if q.suffix in ('.cpp', '.hpp'))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--max-lines', type=int, default=450)
    ap.add_argument('--max-fn', type=int, default=80)
    ap.add_argument('dirs', nargs='*', default=['sim', 'python/src'])
    a = ap.parse_args()
    bad = 0
    for p in sources(a.dirs):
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
