#!/usr/bin/env python3
"""Runs the fenced code blocks of README.md, so that its quick starts cannot rot.

Usage: scripts/readme_blocks.py [--list] [FILE.md ...]        (default: README.md)

Run from any directory; every block runs in the repository root, after the artefacts exist
(`cargo xtask fmu`, `cargo xtask wasm`, `pip install -e python`; scripts/test.sh runs it then).
What each fence's language tag means:

  python      run with python3
  bash        run with bash -e
  js          run with node as an ES module
  html        served over HTTP beside node_modules/biped-wasm (= dist/web/pkg) and loaded in
              headless Chromium by scripts/readme_page.mjs: fails on a page error, a console
              error or warning, a failed request, or an <output> still empty after 30 s
  text        prose (a file tree, a table): not run
  (no tag)    commands shown, not run here (the two top-level commands): each line's program
              must be an executable file of the repository

Any other tag is an error, so that no block goes unchecked by accident. It also checks every
relative link of README.md, docs/*.md, python/README.md and wasm/README.md: the file exists, and
a `#fragment` names one of its headings. Exit status 1 when a block or a link fails, 2 on a
usage error.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FENCE = re.compile(r"^```([A-Za-z0-9_-]*)\s*$")
TIMEOUT_S = int(os.environ.get("README_BLOCKS_TIMEOUT", "120"))
# The interpreter and file suffix of each language that runs as a program.
PROGRAMS = {"python": (["python3"], ".py"), "bash": (["bash", "-e"], ".sh"), "js": (["node"], ".mjs")}
NOT_RUN = {"text"}
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
LINKED_DOCS = ["README.md", "docs/*.md", "python/README.md", "wasm/README.md"]


def anchor(heading: str) -> str:
    """The fragment a Markdown renderer (GitHub's rule) gives a heading."""
    text = re.sub(r"[`*_]", "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def outside_fences(text: str) -> list[str]:
    """The lines of `text` that are not inside a fenced block."""
    lines, fenced = [], False
    for line in text.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced:
            lines.append(line)
    return lines


def broken_links(path: Path) -> list[str]:
    """The relative links of `path` whose file or heading does not exist."""
    problems = []
    for line in outside_fences(path.read_text(encoding="utf-8")):
        for target in LINK.findall(line):
            if re.match(r"^[a-z]+:", target):
                continue  # http(s), mailto: not followed
            file, _, fragment = target.partition("#")
            linked = (path.parent / file).resolve() if file else path
            if not linked.exists():
                problems.append(f"{target}: no such file")
            elif fragment and linked.suffix == ".md":
                headings = [anchor(l.lstrip("#")) for l in outside_fences(linked.read_text(encoding="utf-8")) if l.startswith("#")]
                if fragment not in headings:
                    problems.append(f"{target}: no heading #{fragment} in {linked.relative_to(ROOT)}")
    return problems


def blocks(path: Path) -> list[tuple[int, str, str]]:
    """(line of the opening fence, language tag, body) of every fenced block of `path`."""
    found, lang, start, body = [], None, 0, []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        m = FENCE.match(line)
        if lang is None and m:
            lang, start, body = m.group(1), number, []
        elif lang is not None and line.strip() == "```":
            found.append((start, lang, "\n".join(body) + "\n"))
            lang = None
        elif lang is not None:
            body.append(line)
    if lang is not None:
        raise ValueError(f"{path}:{start}: the fenced block never closes")
    return found


def check_commands(body: str) -> tuple[bool, str]:
    """A block of commands shown only: each line's program must be an executable of the repository."""
    problems = []
    for line in body.splitlines():
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        program = ROOT / words[0]
        if not (program.is_file() and os.access(program, os.X_OK)):
            problems.append(f"{words[0]}: not an executable file of the repository")
    return not problems, "\n".join(problems)


def run_block(lang: str, body: str, scratch: Path, index: int) -> tuple[bool, str]:
    """Runs one block; (passed, its output)."""
    if lang == "":
        return check_commands(body)
    if lang == "html":
        command, suffix = ["node", str(ROOT / "scripts/readme_page.mjs")], ".html"
    else:
        command, suffix = PROGRAMS[lang]
    file = scratch / f"block{index}{suffix}"
    file.write_text(body, encoding="utf-8")
    # A session of its own, so that a timeout ends the block's children (a build, a server) too.
    with subprocess.Popen([*command, str(file)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, start_new_session=True) as proc:
        try:
            output, _ = proc.communicate(timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            output, _ = proc.communicate()
            return False, f"timed out after {TIMEOUT_S} s\n{output}"
    return proc.returncode == 0, output


def main(argv: list[str]) -> int:
    listing = "--list" in argv
    names = [a for a in argv if a != "--list"]
    if any(a.startswith("-") for a in names):
        print(__doc__, file=sys.stderr)
        return 2
    files = [Path(n).resolve() for n in names] or [ROOT / "README.md"]
    failed = ran = 0
    with tempfile.TemporaryDirectory(prefix="readme-blocks-") as tmp:
        for path in files:
            for index, (line, lang, body) in enumerate(blocks(path)):
                where = f"{path.relative_to(ROOT)}:{line} [{lang or 'commands'}]"
                if lang not in PROGRAMS and lang not in NOT_RUN and lang not in ("", "html"):
                    print(f"[readme] {where}: unknown language tag (see scripts/readme_blocks.py)")
                    failed += 1
                    continue
                if listing or lang in NOT_RUN:
                    print(f"[readme] {where}: {'listed' if listing else 'not run'}")
                    continue
                start = time.monotonic()
                passed, output = run_block(lang, body, Path(tmp), index)
                ran += 1
                print(f"[readme] {where}: {'ok' if passed else 'FAILED'} ({time.monotonic() - start:.1f} s)")
                if not passed or os.environ.get("README_BLOCKS_VERBOSE"):
                    print("".join(f"    {l}\n" for l in output.rstrip().splitlines()))
                failed += not passed
    if listing:
        return 1 if failed else 0
    links = bad = 0
    for pattern in LINKED_DOCS:
        for path in sorted(ROOT.glob(pattern)):
            problems = broken_links(path)
            links += 1
            for p in problems:
                print(f"[readme] {path.relative_to(ROOT)}: broken link {p}")
            bad += len(problems)
    print(f"[readme] {ran} blocks checked, {failed} failed; links of {links} Markdown files checked, {bad} broken")
    failed += bad
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
