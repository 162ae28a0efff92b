#!/usr/bin/env python3
"""The docs check: every relative link and every `docs/...` file named in README.md and docs/*.md
exists, and the README's first command block runs scripts that exist, the test command being the
one CI runs (.ci/run). Prints each problem; exit 1 when there is one.

    tests/docs/check_docs.py SOURCE_DIR
"""
import os
import re
import sys


def documents(root):
    docs = os.path.join(root, "docs")
    names = sorted(n for n in os.listdir(docs) if n.endswith(".md"))
    return [os.path.join(root, "README.md")] + [os.path.join(docs, n) for n in names]


def broken_links(root, path, text):
    problems = []
    for match in re.finditer(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        target = match.group(1)
        if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        if not os.path.exists(os.path.normpath(os.path.join(os.path.dirname(path), target))):
            problems.append(f"{os.path.relpath(path, root)}: link to a missing file: {target}")
    for name in sorted(set(re.findall(r"\bdocs/[A-Za-z0-9_./-]+\.(?:md|png|svg)\b", text))):
        if not os.path.exists(os.path.join(root, name)):
            problems.append(f"{os.path.relpath(path, root)}: names a missing file: {name}")
    return problems


def first_block_problems(root, readme):
    block = re.search(r"```sh\n(.*?)```", readme, re.S)
    if not block:
        return ["README.md: no ```sh command block"]
    commands = [line.split("#")[0].strip() for line in block.group(1).splitlines()]
    commands = [c for c in commands if c]
    problems = []
    for command in commands:
        script = re.match(r"bash (\S+)", command)
        if not script or not os.path.isfile(os.path.join(root, script.group(1))):
            problems.append(f"README.md: the first block runs what is not a script here: {command}")
    ci = open(os.path.join(root, ".ci", "run")).read()
    tests = commands[-1].split() if commands else []
    if len(tests) < 2 or f"bash {tests[1]}" not in ci:
        problems.append("README.md: the first block's test command is not what .ci/run runs")
    return problems


def main():
    root = os.path.abspath(sys.argv[1])
    problems = []
    for path in documents(root):
        problems += broken_links(root, path, open(path, encoding="utf-8").read())
    problems += first_block_problems(root, open(os.path.join(root, "README.md")).read())
    for problem in problems:
        print(problem)
    print(f"check_docs: {len(documents(root))} documents, {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
