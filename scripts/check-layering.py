#!/usr/bin/env python3
"""Fails on a dependency arrow between workspace packages that the design forbids.

The design: dependencies point one way,

    mdl-core  <-  mdl-sim  <-  mdl-agents  <-  mdl-report  <-  {mdlsim, mdl-viewer, mdl-py}

so mdl-core depends on no workspace crate, mdl-sim only on mdl-core, mdl-agents only on mdl-core
and mdl-sim, mdl-report (a sweep's tables, files and figures, which two front ends write alike)
on those three, and the three front ends on those four but never on each other. Dev-dependencies are
exempt from that, except that they too may not point up the layers. Besides:

* mdl-core depends on nothing heavier than nalgebra and serde (no physics, no I/O, no threads; it
  must build for wasm32): its normal and build dependencies are held to ALLOWED_CORE_DEPS, what it
  uses today plus nalgebra. Adding one means adding it there, on purpose.
* Rapier types never appear outside mdl-sim: no other package has a normal or build dependency on
  rapier or parry.

Reads `cargo metadata --format-version 1 --no-deps` for the workspace this script lives in, or the
JSON in FILE with `--metadata FILE` (`-` for stdin; how the check itself is tested). Python 3
standard library only. Exit status 0 when every arrow is allowed, 1 when one is not, 2 when the
metadata cannot be read.
"""

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

FRONT_ENDS = ("mdlsim", "mdl-viewer", "mdl-py")

# Lower layers first; a package may depend (normally) only on packages of a strictly lower layer.
LAYERS = {
    "mdl-core": 0,
    "mdl-sim": 1,
    "mdl-agents": 2,
    "mdl-report": 3,
    **{name: 4 for name in FRONT_ENDS},
}

RULES = {
    "mdl-core": "mdl-core depends on no workspace crate",
    "mdl-sim": "mdl-sim depends only on mdl-core",
    "mdl-agents": "mdl-agents depends only on mdl-core and mdl-sim",
    "mdl-report": "mdl-report depends only on mdl-core, mdl-sim and mdl-agents",
    **{
        name: "the front ends (mdlsim, mdl-viewer, mdl-py) depend only on mdl-core, mdl-sim, "
        "mdl-agents and mdl-report, never on each other"
        for name in FRONT_ENDS
    },
}

DEV_RULE = "dev-dependencies may not point up the layers (mdl-core <- mdl-sim <- mdl-agents <- mdl-report <- front ends)"

# mdl-core's normal and build dependencies: what it uses today, plus nalgebra.
ALLOWED_CORE_DEPS = {"serde", "thiserror", "crc32fast", "libm", "nalgebra"}
CORE_RULE = (
    "mdl-core depends on nothing heavier than nalgebra and serde (no physics, no I/O, no threads; "
    "it builds for wasm32): allowed are " + ", ".join(sorted(ALLOWED_CORE_DEPS))
)

PHYSICS = re.compile(r"^(rapier|parry)[23]d(-f64)?$")
PHYSICS_HOME = "mdl-sim"
PHYSICS_RULE = "Rapier types never appear outside mdl-sim: only mdl-sim depends on rapier/parry"


def load_metadata(path):
    if path is not None:
        try:
            if path == "-":
                return json.load(sys.stdin)
            with open(path, encoding="utf-8") as f:
                return json.load(f)
        except (OSError, ValueError) as e:
            print(f"layering: cannot read metadata from {path}: {e}", file=sys.stderr)
            sys.exit(2)
    root = Path(__file__).resolve().parent.parent
    cargo = os.environ.get("CARGO", "cargo")
    cmd = [cargo, "metadata", "--format-version", "1", "--no-deps",
           "--manifest-path", str(root / "Cargo.toml")]
    try:
        out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"layering: `{' '.join(cmd)}` failed: {e}", file=sys.stderr)
        sys.exit(2)
    return json.loads(out)


def kind_of(dep):
    return dep.get("kind") or "normal"  # cargo writes null for a normal dependency


def check(meta):
    """Returns (package count, arrow count, list of violation messages)."""
    members = set(meta.get("workspace_members") or [])
    packages = [p for p in meta["packages"] if not members or p["id"] in members]
    names = {p["name"] for p in packages}
    errors = []

    for name in sorted(names - LAYERS.keys()):
        errors.append(f"package {name} has no place in the layering; give it a layer in "
                      f"scripts/check-layering.py (LAYERS) before it joins the workspace")

    arrows = set()
    for pkg in sorted(packages, key=lambda p: p["name"]):
        src = pkg["name"]
        for dep in pkg["dependencies"]:
            dst, kind = dep["name"], kind_of(dep)  # the package name, whatever it is renamed to
            target = f" [target {dep['target']}]" if dep.get("target") else ""
            arrow = f"{src} -> {dst} ({kind}{target})"

            if dst in names:
                if (src, dst, kind) in arrows:
                    continue  # the same arrow again for another target
                arrows.add((src, dst, kind))
                if src not in LAYERS or dst not in LAYERS:
                    continue  # reported above
                if kind == "dev":
                    if LAYERS[dst] > LAYERS[src]:
                        errors.append(f"forbidden arrow {arrow}: {DEV_RULE}")
                elif LAYERS[dst] >= LAYERS[src]:
                    errors.append(f"forbidden arrow {arrow}: {RULES[src]}")
                continue

            if kind == "dev":
                continue
            if src == "mdl-core" and dst not in ALLOWED_CORE_DEPS:
                errors.append(f"forbidden arrow {arrow}: {CORE_RULE}")
            if PHYSICS.match(dst) and src != PHYSICS_HOME:
                errors.append(f"forbidden arrow {arrow}: {PHYSICS_RULE}")

    return len(packages), len(arrows), errors


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--metadata", metavar="FILE",
                        help="read `cargo metadata --format-version 1 --no-deps` JSON from FILE "
                             "('-' for stdin) instead of running cargo")
    args = parser.parse_args()

    n, m, errors = check(load_metadata(args.metadata))
    if errors:
        for e in errors:
            print(f"layering: {e}", file=sys.stderr)
        print(f"layering: {n} packages, {m} arrows, {len(errors)} forbidden", file=sys.stderr)
        return 1
    print(f"layering: {n} packages, {m} arrows, all allowed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
