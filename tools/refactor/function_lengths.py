#!/usr/bin/env python3
"""Lists the longest function bodies of the libraries and apps/ (the project's limit is 120
lines; tests, tools, fuzz targets and benchmarks are exempt).

    /usr/bin/python3 tools/refactor/function_lengths.py [--top N] [--limit 120]

A function is a brace block at namespace level (or a member defined in a class body) whose
opening line looks like a definition: it has a parameter list and is not a class, struct,
enum, namespace or initialiser. Lambdas count as part of the function that holds them. Exits
1 when any function is longer than the limit."""
import argparse
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
FOLDERS = ["core", "dsp", "array", "positioning", "ocean", "io", "frontend", "calibration", "simulation", "design",
           "apps"]
NOT_FUNCTION = re.compile(r"^\s*(namespace|class|struct|enum|union|extern)\b|=\s*$|=\s*\{")


def strip(text):
    """Removes comments, strings and character literals, keeping the line structure."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    lines = strip(path.read_text(errors="replace")).split("\n")
    stack = []  # (kind, start line, header)
    found = []
    for number, line in enumerate(lines, 1):
        for k, c in enumerate(line):
            if c == "{":
                inside_function = any(kind == "function" for kind, _, _ in stack)
                header = " ".join(l.strip() for l in lines[max(0, number - 4):number - 1]) + " " + line[:k]
                header = header.split(";")[-1].split("}")[-1].strip()
                is_function = (not inside_function and "(" in header and ")" in header
                               and not NOT_FUNCTION.search(header))
                stack.append(("function" if is_function else "block", number, header))
            elif c == "}" and stack:
                kind, start, header = stack.pop()
                if kind == "function":
                    name = re.findall(r"([~\w:]+(?:operator\S*)?)\s*\(", header)
                    found.append((number - start + 1, f"{path.relative_to(ROOT)}:{start}", name[0] if name else header))
    return found


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("--limit", type=int, default=120)
    args = parser.parse_args()
    everything = []
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*")):
            if path.suffix in (".cpp", ".hpp") and "build" not in path.parts:
                everything += functions(path)
    everything.sort(reverse=True)
    for length, where, name in everything[:args.top]:
        print(f"{length:5d}  {where}  {name}")
    over = [f for f in everything if f[0] > args.limit]
    print(f"{len(everything)} functions; {len(over)} longer than {args.limit} lines")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
