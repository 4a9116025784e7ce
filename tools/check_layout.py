#!/usr/bin/env python3
"""Checks the house rules that the build cannot: source files under 600 lines, functions under
120 lines, no include cycle between the folders of src/, and no linear-solver backend name as a
string literal outside the backend registry and the backends' own files.

    tools/check_layout.py [--max-file 600] [--max-function 120] [ROOT]

Functions are found by their braces: a definition is a line at namespace level (no indentation)
that opens a brace and is not a namespace, class, struct, enum or initializer; its length runs
to the matching closing brace. Member functions defined inside a class body are counted the same
way at their own indentation. Lines are counted as written, comments and blanks included.
Backend names are the registry's rows (src/solvers/backend_registry.cpp, `{"name", ...`); a
literal of one elsewhere is a name test the registry should answer. solver_options.hpp may name the
default (a test checks that it is the registry's first row).
Exit status 1 names every file, function, cycle and name that breaks a rule; 0 prints a summary.
"""
import argparse
import os
import re
import sys

SOURCE = (".cpp", ".hpp")
NOT_FUNCTION = re.compile(r"^\s*(namespace|class|struct|enum|union|extern|template\s*<[^>]*>\s*(class|struct))\b")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"/]+)/[^"]+"')
REGISTRY = os.path.join("src", "solvers", "backend_registry.cpp")
# The backends' own files and the default's one mention.
NAMES_ALLOWED = re.compile(r"src/solvers/(backend_registry\.cpp|cholmod_solver|petsc_|eigen_cg_solver|solver_options\.hpp)")


def sources(root):
    for base, _, files in os.walk(os.path.join(root, "src")):
        for f in sorted(files):
            if f.endswith(SOURCE):
                yield os.path.join(base, f)


def strip(line):
    """The line without // comments and string or character literals (braces inside them do not count)."""
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])*'", "''", line)
    return line.split("//", 1)[0]


def functions(lines):
    """(name, first line, length) of every brace-delimited function body."""
    out = []
    depth = 0
    stack = []  # (depth at open, first line, name or None)
    pending = []  # the lines of a declaration that has not opened its brace yet
    for k, raw in enumerate(lines):
        line = strip(raw)
        for ch in line:
            if ch == "{":
                head = " ".join(pending + [line.split("{", 1)[0]]).strip()
                name = function_name(head)
                stack.append((depth, k, name if depth_is_code(stack) else None))
                depth += 1
                pending = []
            elif ch == "}":
                depth -= 1
                if stack:
                    d, first, name = stack.pop()
                    if name:
                        out.append((name, first + 1, k - first + 1))
        if line.strip().endswith((";", "}", "{")) or line.strip().startswith("#") or not line.strip():
            pending = []
        else:
            pending.append(line.strip())
            pending = pending[-4:]
    return out


HEAD = re.compile(r"([~\w:]+|operator\S+)\s*\(.*\)\s*(const)?\s*(noexcept)?\s*(override|final)?\s*(->\s*[\w:<>, ]+)?\s*(:.*)?$")
CONTROL = re.compile(r"^(if|for|while|switch|catch|do|else|return)\b|[=\[]\s*$|\]\s*\(")


def function_name(head):
    """The name of the function whose body a brace after `head` opens, or None."""
    if "(" not in head or NOT_FUNCTION.match(head) or CONTROL.search(head):
        return None
    m = HEAD.search(head)
    return m.group(1) if m else None


def depth_is_code(stack):
    """True while no function body encloses the brace: a lambda or block inside a function is part of it."""
    return not any(name for _, _, name in stack)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", nargs="?", default=os.path.join(os.path.dirname(__file__), ".."))
    ap.add_argument("--max-file", type=int, default=600)
    ap.add_argument("--max-function", type=int, default=120)
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    problems = []
    edges = {}
    n_files = n_functions = 0
    for path in sources(root):
        rel = os.path.relpath(path, root)
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
        n_files += 1
        if len(lines) > a.max_file:
            problems.append(f"{rel}: {len(lines)} lines (limit {a.max_file})")
        for name, first, length in functions(lines):
            n_functions += 1
            if length > a.max_function:
                problems.append(f"{rel}:{first}: function {name} has {length} lines (limit {a.max_function})")
        folder = rel.split(os.sep)[1]
        for line in lines:
            m = INCLUDE.match(line)
            if m and m.group(1) != folder:
                edges.setdefault(folder, set()).add(m.group(1))
    problems += backend_names_outside_registry(root)
    for cycle in cycles(edges):
        problems.append("folder cycle: " + " -> ".join(cycle))
    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"layout ok: {n_files} files, {n_functions} functions, folders {layers(edges)}")
    return 0


def backend_names_outside_registry(root):
    """A string literal of a registered backend's name outside the registry and the backends' files."""
    with open(os.path.join(root, REGISTRY), encoding="utf-8") as f:
        names = re.findall(r'^\s*\{"([\w-]+)",', f.read(), re.M)
    if not names:
        return [f"{REGISTRY}: no backend rows found"]
    literal = re.compile(r'"(' + "|".join(map(re.escape, names)) + r')"')
    found = []
    for path in sources(root):
        rel = os.path.relpath(path, root).replace(os.sep, "/")
        if NAMES_ALLOWED.match(rel):
            continue
        with open(path, encoding="utf-8") as f:
            for k, line in enumerate(f, 1):
                code = line.split("//", 1)[0]
                if literal.search(code):
                    found.append(f"{rel}:{k}: backend name outside the registry: {line.strip()}")
    return found


def cycles(edges):
    """Each include cycle between folders once, as a list of folders ending where it starts."""
    found = []
    seen = set()

    def walk(node, path):
        for nxt in sorted(edges.get(node, ())):
            if nxt in path:
                cyc = path[path.index(nxt):] + [nxt]
                key = frozenset(cyc)
                if key not in seen:
                    seen.add(key)
                    found.append(cyc)
            elif len(path) < 12:
                walk(nxt, path + [nxt])

    for start in sorted(edges):
        walk(start, [start])
    return found


def layers(edges):
    """The folders ordered from the bottom layer up (for the summary line)."""
    folders = set(edges) | {d for v in edges.values() for d in v}
    order = []
    while folders:
        ready = sorted(f for f in folders if not (edges.get(f, set()) & folders) - {f})
        if not ready:
            return "(cyclic)"
        order += ready
        folders -= set(ready)
    return " < ".join(order)


if __name__ == "__main__":
    sys.exit(main())
