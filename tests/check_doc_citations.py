#!/usr/bin/env python3
"""Every citation of the documentation in the code resolves, and none cites the old documents.

Usage: check_doc_citations.py REPO_ROOT. Reads every tracked (or new, not ignored) text file
outside docs/, build*/, .git/ and .ci/ and checks each citation of these forms:

  docs/theory.md §2.4                    a heading of theory.md numbered 2.4 ("### 2.4 Fitting ...");
                                         numbers chained right after it ("§1.1, §1.4", "§1.2–1.4")
                                         too, and "§7.2 table A" needs a "**Table A." there
  docs/performance.md, "Build notes"     a heading with exactly that text (also with escaped quotes
                                         inside C++ strings; further quoted headings chained by ",",
                                         "and", "or" belong to the same file; the heading may start
                                         the next line)
  docs/file-formats.md#modesh5-a-modal-model   a heading whose GitHub-style anchor that is
  docs/scene-format.md, docs/data/       the file or folder exists
  README.md, "Layout"                    likewise for the top-level read-me (also with an anchor)

It fails (exit 1, each problem as file:line) on a citation that does not resolve, on the read-me
named without ".md" (the old form, which cited sections it no longer has), and on any mention of
the two documents that lived outside the repository or of the folder beside it. Before checking
the repository it checks itself on a small tree with good and broken citations, so that it cannot
pass by finding nothing."""
import os
import re
import subprocess
import sys
import tempfile

# Spelled in pieces so that this file passes its own check.
DOCS = "docs" + "/"
READ_ME = "READ" + "ME"
FORBIDDEN = ["DESIGN" + ".md", "formulas" + ".md", ".." + "/shared"]
SKIP_TOP = (".git", ".ci", "docs")

HEADING = re.compile(r"^(#{1,6})[ \t]+(.+?)[ \t]*#*[ \t]*$")
NUMBERED = re.compile(r"^(\d+(?:\.\d+)*)\.?(?:\s|$)")
PATH = re.compile(r"(?<![\w/.-])" + re.escape(DOCS) + r"[A-Za-z0-9_./-]*[A-Za-z0-9_/]")
README_WORD = re.compile(r"(?<![\w/.-])" + READ_ME + r"(?![A-Za-z_])")
ANCHOR = re.compile(r"#([\w-]+)")
QUOTED = re.compile(r",[ \t]*(\\?\")(.+?)\1")
CHAINED = re.compile(r"[ \t]*(?:,|\band\b|\bor\b)[ \t]*(\\?\")(.+?)\1")
SECTION = re.compile(r"[ \t]*§(\d+(?:\.\d+)*)")
CHAINED_SECTION = re.compile(r"[ \t]*(?:(?:,|\band\b)[ \t]*§|[–-][ \t]*§?)(\d+(?:\.\d+)*)(?!\w|\.\d)")
TABLE = re.compile(r"[ \t]+table[ \t]+([A-Z])\b")
COMMENT_LEAD = re.compile(r"^[ \t]*(?://+|#+|\*+|;+)?[ \t]*")


def anchor_of(text):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")


class Markdown:
    def __init__(self, path):
        self.headings, self.anchors, self.numbers, self.text = [], set(), set(), ""
        if not os.path.isfile(path):
            return
        with open(path, encoding="utf-8") as f:
            self.text = f.read()
        fenced = False
        seen = {}
        for line in self.text.splitlines():
            if line.lstrip().startswith("```"):
                fenced = not fenced
                continue
            m = None if fenced else HEADING.match(line)
            if not m:
                continue
            text = m.group(2)
            self.headings.append(text)
            a = anchor_of(text)
            n = seen.get(a, 0)
            seen[a] = n + 1
            self.anchors.add(a if n == 0 else f"{a}-{n}")
            num = NUMBERED.match(text)
            if num:
                self.numbers.add(num.group(1))


def source_files(root):
    """Tracked and new (not ignored) files, relative to root; every file when root is no git tree."""
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             capture_output=True, check=True).stdout.decode("utf-8", "replace")
        names = sorted(set(n for n in out.split("\0") if n))
    except (OSError, subprocess.CalledProcessError):
        names = []
        for dirpath, dirs, files in os.walk(root):
            dirs[:] = [d for d in dirs if not (dirpath == root and (d in SKIP_TOP or d.startswith("build")))]
            names += [os.path.relpath(os.path.join(dirpath, f), root) for f in files]
        names.sort()
    keep = []
    for name in names:
        top = name.replace(os.sep, "/").split("/")[0]
        if "/" in name.replace(os.sep, "/") and (top in SKIP_TOP or top.startswith("build")):
            continue
        keep.append(name)
    return keep


def check(root):
    """(problems, number of citations resolved): problems as (file, line, citation, why)."""
    docs = {}

    def md(rel):
        if rel not in docs:
            docs[rel] = Markdown(os.path.join(root, rel))
        return docs[rel]

    problems, resolved = [], 0
    for name in source_files(root):
        path = os.path.join(root, name)
        if not os.path.isfile(path):
            continue
        with open(path, "rb") as f:
            data = f.read()
        if b"\0" in data:
            continue
        lines = data.decode("utf-8", "replace").splitlines()
        for i, line in enumerate(lines):
            where = (name, i + 1)
            for word in FORBIDDEN:
                if word in line:
                    problems.append(where + (word, "outside the repository: cite docs/ instead"))
            # The next line, for a quoted heading that starts it (a path and a comma end this line).
            following = COMMENT_LEAD.sub("", lines[i + 1], count=1) if i + 1 < len(lines) else ""
            targets = [(m, m.group(0)) for m in PATH.finditer(line)]
            for m in README_WORD.finditer(line):
                if line.startswith(".md", m.end()):
                    targets.append((m, READ_ME + ".md"))
                else:
                    problems.append(where + (line[m.start():m.end() + 20].strip(),
                                             f"cite {READ_ME}.md with a heading, or the section of docs/ that holds it"))
            for m, target in targets:
                rest = line[m.start() + len(target):]
                target = target.rstrip(".")
                cite = target
                if not os.path.exists(os.path.join(root, target)):
                    problems.append(where + (cite, "no such file or folder"))
                    continue
                doc = md(target) if target.endswith(".md") else None
                a = ANCHOR.match(rest)
                q = QUOTED.match(rest)
                if q is None and re.fullmatch(r",[ \t]*", rest) and following.startswith(("\"", "\\\"")):
                    rest = ", " + following
                    q = QUOTED.match(rest)
                s = SECTION.match(rest)
                if doc is not None and q is None and re.match(r",[ \t]*\\?\"", rest):
                    problems.append(where + (cite + rest.rstrip(), "the quoted heading does not end on this line"))
                    continue
                if doc is not None and a:
                    cite += "#" + a.group(1)
                    if a.group(1) not in doc.anchors:
                        problems.append(where + (cite, "no heading with this anchor"))
                        continue
                elif doc is not None and q:
                    for q in chained_matches(q, CHAINED, rest):
                        heading = q.group(2)
                        if heading not in doc.headings:
                            problems.append(where + (f'{target}, "{heading}"', "no heading with exactly this text"))
                        else:
                            resolved += 1
                    continue
                elif doc is not None and s:
                    for s in chained_matches(s, CHAINED_SECTION, rest, after=lambda m: table_end(rest, m)):
                        number = s.group(1)
                        if number not in doc.numbers:
                            problems.append(where + (f"{target} §{number}", "no section with this number"))
                        else:
                            resolved += 1
                        t = TABLE.match(rest, s.end())
                        if t and f"**Table {t.group(1)}." not in doc.text:
                            problems.append(where + (f"{target} §{number} table {t.group(1)}", "no such table"))
                    continue
                resolved += 1
    return problems, resolved


def chained_matches(first, chained, rest, after=lambda m: m.end()):
    """`first`, then each match of `chained` that follows the previous one in `rest` ("§1.1, §1.4")."""
    m = first
    while m:
        yield m
        m = chained.match(rest, after(m))


def table_end(rest, section):
    """Where a section citation ends: after its "table A" when it names one."""
    t = TABLE.match(rest, section.end())
    return t.end() if t else section.end()


def write(root, rel, text):
    os.makedirs(os.path.dirname(os.path.join(root, rel)) or root, exist_ok=True)
    with open(os.path.join(root, rel), "w", encoding="utf-8") as f:
        f.write(text)


def self_check():
    with tempfile.TemporaryDirectory() as tmp:
        write(tmp, DOCS + "theory.md", "# T\n## 2. FFAT maps\n### 2.4 Fitting Ψ_j\n#### 5.2.1 Hinge\n```\n### 9.9 fenced\n```\n"
                                       "**Table A. James**\n")
        write(tmp, DOCS + "x.md", "# X\n## `*.modes.h5`: a modal model\n## The planner's estimates\n")
        write(tmp, READ_ME + ".md", "# r\n## Quick start (Debian 12, as root)\n")
        good = (f"// {DOCS}theory.md §2.4, §5.2.1 and {DOCS}theory.md §2 table A; {DOCS}x.md#modesh5-a-modal-model\n"
                f"f(\"see {DOCS}x.md, \\\"The planner's estimates\\\"\"); # {READ_ME}.md, \"Quick start (Debian 12, as root)\"\n"
                f"// {DOCS}x.md,\n//   \"`*.modes.h5`: a modal model\" and {DOCS}theory.md.\n")
        broken = (f"// {DOCS}theory.md §2.5\n// {DOCS}x.md, \"The planners estimates\"\n// {DOCS}x.md#nowhere\n"
                  f"// {DOCS}theory.md §9.9, {FORBIDDEN[1]} §2\n// the {READ_ME}'s recipe; {DOCS}y.md\n"
                  f"// {DOCS}theory.md §2 table B\n// {DOCS}x.md, \"The planner's\n// estimates\"\n")
        write(tmp, "src/good.cpp", good)
        write(tmp, "src/broken.cpp", broken)
        write(tmp, DOCS + "ignored.h", broken)
        write(tmp, "build-x/ignored.h", broken)
        problems, resolved = check(tmp)
        found = [(f.replace(os.sep, "/"), line) for f, line, _, _ in problems]
        expect = [("src/broken.cpp", n) for n in (1, 2, 3, 4, 4, 5, 5, 6, 7)]
        if sorted(found) != expect or resolved != 9:
            print("check_doc_citations: the self-check found", problems, f"({resolved} resolved) instead of", expect)
            return False
    return True


def main():
    if len(sys.argv) != 2:
        print("usage: check_doc_citations.py REPO_ROOT")
        return 2
    if not self_check():
        return 1
    root = sys.argv[1]
    if not os.path.isfile(os.path.join(root, DOCS + "theory.md")):
        print("check_doc_citations: no", DOCS + "theory.md under", root)
        return 1
    problems, resolved = check(root)
    for path, line, cite, why in problems:
        print(f"{path}:{line}: {cite}: {why}")
    if problems:
        print(f"{len(problems)} citation(s) do not resolve ({resolved} do)")
        return 1
    if resolved == 0:
        print("check_doc_citations: found no citation at all under", root)
        return 1
    print(f"every citation of the documentation resolves ({resolved} citations)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
