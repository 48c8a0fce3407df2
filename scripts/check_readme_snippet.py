#!/usr/bin/env python3
"""Checks that the C++ excerpt under README.md's "A model in a few lines" is still in the
program it is taken from: every line of the block, except the `// …` marks of what is left out,
must occur in the source file, in the same order (leading spaces ignored).

Usage: check_readme_snippet.py README.md examples/tutorial/step-01/main.cpp
"""
import sys


def snippet(readme: str) -> list[str]:
    text = open(readme, encoding="utf-8").read()
    start = text.index("## A model in a few lines")
    block = text.index("```cpp\n", start) + len("```cpp\n")
    end = text.index("```", block)
    return [line.strip() for line in text[block:end].splitlines()]


def main() -> int:
    readme, source = sys.argv[1], sys.argv[2]
    lines = [l for l in snippet(readme) if l and l != "// …"]
    code = [l.strip() for l in open(source, encoding="utf-8").read().splitlines()]
    at = 0
    for line in lines:
        try:
            at = code.index(line, at) + 1
        except ValueError:
            print(f"{readme}: the line '{line}' of the excerpt is not in {source} "
                  f"(after line {at})")
            return 1
    print(f"{readme}: {len(lines)} lines of the excerpt found in {source} in order")
    return 0


if __name__ == "__main__":
    sys.exit(main())
