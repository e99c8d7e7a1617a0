#!/usr/bin/env python3
"""Compares two `biped reproduce --out DIR` folders: every file must be byte-identical, apart
from the wall times (REPORT.md's "in N s wall (N s computing)" and phase-time rows,
reproduction.json's "timings"). Exit 0 when they match, 1 with the differing files listed.

Usage: scripts/compare-reproduce.py BEFORE_DIR AFTER_DIR
"""
import json
import re
import sys
from pathlib import Path


def normalised(path: Path) -> bytes:
    data = path.read_bytes()
    if path.name == "REPORT.md":
        text = data.decode("utf-8")
        text = re.sub(r"in [0-9.]+ s wall \([0-9.]+ s computing\)", "in T s wall (T s computing)", text)
        # The phase-time table: "| phase | 1.23 |" rows between its header and the next section.
        head, sep, rest = text.partition("## Phase times\n")
        if sep:
            table, sep2, tail = rest.partition("\n## ")
            table = re.sub(r"\| [0-9.]+ \|\n", "| T |\n", table + "\n")
            text = head + sep + table + sep2 + tail
        return text.encode("utf-8")
    if path.name == "reproduction.json":
        value = json.loads(data)
        for t in value.get("timings", []):
            t["seconds"] = 0.0
        return json.dumps(value, sort_keys=True).encode("utf-8")
    return data


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    a, b = Path(sys.argv[1]), Path(sys.argv[2])
    names_a = {p.relative_to(a) for p in a.rglob("*") if p.is_file()}
    names_b = {p.relative_to(b) for p in b.rglob("*") if p.is_file()}
    bad = [f"only in {a}: {n}" for n in sorted(names_a - names_b)]
    bad += [f"only in {b}: {n}" for n in sorted(names_b - names_a)]
    for n in sorted(names_a & names_b):
        if normalised(a / n) != normalised(b / n):
            bad.append(f"differs: {n}")
    for line in bad:
        print(line)
    print(f"{len(names_a & names_b)} files compared, {len(bad)} differences")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
