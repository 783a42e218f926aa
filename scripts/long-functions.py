#!/usr/bin/env python3
"""scripts/long-functions.py [LIMIT] [PATH...] — C functions (and OpenCL C
helpers) longer than LIMIT lines (default 120), counted from the line of the
opening brace's signature to the closing brace, in the tracked .c/.h/.cl
files under PATH (default host kernels tests include). Comments and strings
are skipped when matching braces. Prints `lines file:line name`, longest
first, and the count."""
import re
import subprocess
import sys


def strip(text):
    """Blank out comments, strings and character literals, keeping newlines."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + re.sub(r"[^\n]", " ", text[i + 1:j]) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    text = strip(open(path, encoding="utf-8", errors="replace").read())
    lines = text.split("\n")
    depth, start, name = 0, None, None
    for no, line in enumerate(lines, 1):
        for k, ch in enumerate(line):
            if ch == "{":
                if depth == 0:
                    head = " ".join(lines[max(0, no - 4):no - 1]) + " " + line[:k]
                    m = re.search(r"(\w+)\s*\([^;{}]*\)\s*$", head)
                    if m and not re.search(r"\b(struct|enum|union)\s+\w*\s*$", head) and "=" not in head[m.start():]:
                        name, start = m.group(1), no
                        # signature start: walk back to the line holding the name
                        for back in range(no, max(0, no - 4), -1):
                            if re.search(r"\b%s\s*\(" % re.escape(name), lines[back - 1]):
                                start = back
                                break
                    else:
                        name, start = None, None
                depth += 1
            elif ch == "}":
                depth -= 1
                if depth == 0 and name:
                    yield name, start, no - start + 1
                    name = None


def main():
    args = sys.argv[1:]
    limit = 120
    if args and args[0].isdigit():
        limit = int(args.pop(0))
    roots = args or ["host", "kernels", "tests", "include"]
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "--"] + roots,
                           capture_output=True, text=True, check=True).stdout.split()
    rows = []
    for f in files:
        if f.endswith((".c", ".h", ".cl")):
            rows += [(n, f, s, name) for name, s, n in functions(f) if n > limit]
    for n, f, s, name in sorted(rows, reverse=True):
        print(f"{n:5d} {f}:{s} {name}")
    print(f"{len(rows)} functions over {limit} lines")


if __name__ == "__main__":
    main()
