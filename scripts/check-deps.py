#!/usr/bin/env python3
"""Licences and duplicate versions of every package in the workspace's dependency graph.

What `cargo deny check licenses bans` would do here, without installing cargo-deny: read
`cargo metadata` (the whole resolved graph, from Cargo.lock) and

* fail when a package's licence expression cannot be satisfied by the allowed licences below
  (an SPDX expression: `A OR B` needs one side, `A AND B` both; the old `A/B` form is `OR`);
* list the crates present in more than one version (warn only, as cargo-deny's default: most come
  from the GUI and wasm stacks, and deduplicating them is upstream's work). Today's count is
  printed, so a new duplicate shows in the log.

`--metadata FILE` reads the JSON from a file instead (for testing the check).
"""
import json
import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

# Permissive licences compatible with the project's MIT OR Apache-2.0. OFL-1.1 and
# Ubuntu-font-1.0 are the fonts egui ships.
ALLOWED = {
    "MIT", "Apache-2.0", "Apache-2.0 WITH LLVM-exception", "BSD-2-Clause", "BSD-3-Clause",
    "ISC", "Zlib", "Unicode-3.0", "Unicode-DFS-2016", "BSL-1.0", "Unlicense", "0BSD",
    "CC0-1.0", "OFL-1.1", "Ubuntu-font-1.0",
}


def satisfied(expr: str) -> bool:
    """Whether the SPDX expression holds with ALLOWED (parentheses, AND binding tighter than OR)."""
    tokens = re.findall(r"\(|\)|[^\s()]+(?:\s+WITH\s+[^\s()]+)?", expr.replace("/", " OR "))
    pos = 0

    def peek():
        return tokens[pos] if pos < len(tokens) else None

    def take():
        nonlocal pos
        pos += 1
        return tokens[pos - 1]

    def atom():
        t = take()
        if t == "(":
            v = either()
            if take() != ")":
                raise ValueError(expr)
            return v
        return t in ALLOWED

    def both():
        v = atom()
        while peek() == "AND":
            take()
            v = atom() and v
        return v

    def either():
        v = both()
        while peek() == "OR":
            take()
            v = both() or v
        return v

    value = either()
    if pos != len(tokens):
        raise ValueError(expr)
    return value


def main() -> int:
    args = sys.argv[1:]
    if args[:1] == ["--metadata"]:
        data = json.loads(Path(args[1]).read_text())
    else:
        root = Path(__file__).resolve().parent.parent
        out = subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--locked",
             "--manifest-path", str(root / "Cargo.toml")],
            check=True, capture_output=True, text=True).stdout
        data = json.loads(out)
    workspace = set(data["workspace_members"])
    bad = []
    versions = defaultdict(set)
    for p in data["packages"]:
        versions[p["name"]].add(p["version"])
        if p["id"] in workspace:
            continue
        lic = p.get("license")
        try:
            ok = lic is not None and satisfied(lic)
        except ValueError:
            ok = False
        if not ok:
            bad.append(f"{p['name']} {p['version']}: licence {lic!r}")
    dups = sorted(f"{n} ({', '.join(sorted(v))})" for n, v in versions.items() if len(v) > 1)
    for line in bad:
        print(f"deps: not an allowed licence: {line}")
    print(f"deps: {len(data['packages'])} packages, {len(bad)} with a licence not allowed, "
          f"{len(dups)} crates in more than one version (warning only)")
    if dups and "-v" in args:
        print("  " + "\n  ".join(dups))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
