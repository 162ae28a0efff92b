#!/usr/bin/env python3
"""The docs check: every relative link and every `docs/...` file named in README.md and docs/*.md
exists, and so does every #anchor such a link names (a heading of the target, as GitHub derives
anchors); the README's first command block runs scripts that exist, the test command being the
one CI runs (.ci/run); the README stays short (README_MAX_LINES) and links every docs/*.md, which
is its index; each docs/*.md opens with its title and a summary paragraph. Prints each problem;
exit 1 when there is one.

    tests/docs/check_docs.py SOURCE_DIR
"""
import os
import re
import sys

# The README is the first page a newcomer reads: what Furrow is, the first commands, a short
# tour, the layout and the links; everything else belongs in docs/.
README_MAX_LINES = 220


def documents(root):
    docs = os.path.join(root, "docs")
    names = sorted(n for n in os.listdir(docs) if n.endswith(".md"))
    return [os.path.join(root, "README.md")] + [os.path.join(docs, n) for n in names]


def without_code(text):
    """The text outside fenced code blocks (a `#` line in a block is no heading)."""
    return re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)


def anchors(text):
    """The anchors GitHub gives the headings of a Markdown text: lower case, punctuation dropped,
    spaces as hyphens, a repeated one numbered."""
    seen = {}
    result = set()
    for heading in re.findall(r"^#{1,6} +(.+?) *$", without_code(text), re.M):
        slug = re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-")
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        result.add(slug if count == 0 else f"{slug}-{count}")
    return result


def broken_links(root, path, text):
    problems = []
    where = os.path.relpath(path, root)
    for match in re.finditer(r"\]\(([^)#\s]*)(?:#([^)\s]*))?\)", text):
        target, anchor = match.group(1), match.group(2)
        if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        target_path = path
        if target:
            target_path = os.path.normpath(os.path.join(os.path.dirname(path), target))
        if not os.path.exists(target_path):
            problems.append(f"{where}: link to a missing file: {target}")
        elif anchor and target_path.endswith(".md"):
            if anchor not in anchors(open(target_path, encoding="utf-8").read()):
                problems.append(f"{where}: link to a missing heading: {target}#{anchor}")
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


def readme_problems(root, readme):
    problems = []
    lines = readme.count("\n")
    if lines > README_MAX_LINES:
        problems.append(f"README.md: {lines} lines, more than {README_MAX_LINES}: move the detail "
                        "into docs/")
    linked = set(re.findall(r"\]\(docs/([A-Za-z0-9_.-]+\.md)(?:#[^)]*)?\)", readme))
    for path in documents(root)[1:]:
        if os.path.basename(path) not in linked:
            problems.append(f"README.md: no link to docs/{os.path.basename(path)}")
    return problems


def opening_problems(root, path, text):
    """A docs page opens with its title and a paragraph that says what the page is about."""
    blocks = [b for b in re.split(r"\n\s*\n", text.strip()) if b.strip()]
    if len(blocks) < 2 or not re.match(r"# \S", blocks[0]) or "\n" in blocks[0]:
        return [f"{os.path.relpath(path, root)}: does not open with a '# Title' line"]
    if re.match(r"(#|\||```|[-*] |\d+\. |!\[|>)", blocks[1]):
        return [f"{os.path.relpath(path, root)}: no summary paragraph under its title"]
    return []


def main():
    root = os.path.abspath(sys.argv[1])
    problems = []
    for path in documents(root):
        problems += broken_links(root, path, open(path, encoding="utf-8").read())
    for path in documents(root)[1:]:
        problems += opening_problems(root, path, open(path, encoding="utf-8").read())
    readme = open(os.path.join(root, "README.md"), encoding="utf-8").read()
    problems += first_block_problems(root, readme)
    problems += readme_problems(root, readme)
    for problem in problems:
        print(problem)
    print(f"check_docs: {len(documents(root))} documents, {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
