#!/usr/bin/env python3
"""Checks the workspace's crate dependencies against the rules of ARCHITECTURE.md."""
import json
import subprocess
import sys

# crate -> workspace crates it may depend on (normal and build dependencies).
ALLOWED = {
    "tlo2m-core": set(),
    "tlo2m-sequence": {"tlo2m-core"},
    "tlo2m-sim": {"tlo2m-core", "tlo2m-sequence"},
    "tlo2m-mapping": {"tlo2m-core", "tlo2m-sequence"},
    "tlo2m-matching": {"tlo2m-core"},
    "tlo2m-segment": {"tlo2m-core"},
    "tlo2m-learn": {"tlo2m-core", "tlo2m-sequence", "tlo2m-mapping", "tlo2m-matching"},
    "tlo2m-nav": {"tlo2m-core", "tlo2m-sequence", "tlo2m-mapping", "tlo2m-matching", "tlo2m-learn"},
    "tlo2m-eval": None,  # anything but the cli
    "tlo2m-fuzz": {"tlo2m-core", "tlo2m-sequence", "tlo2m-sim", "tlo2m-nav", "tlo2m-learn"},
    "tlo2m-cli": None,
    "tlo2m-py": None,  # the Python bindings: a front end like the cli, which it must not need
}
# The agent must never reach ground truth, not even through another crate.
FORBIDDEN_TRANSITIVE = {"tlo2m-nav": {"tlo2m-sim"}, "tlo2m-learn": {"tlo2m-sim"}}


def main() -> int:
    meta = json.loads(subprocess.check_output(["cargo", "metadata", "--format-version", "1", "--no-deps"]))
    names = {p["name"] for p in meta["packages"]}
    deps = {}
    for p in meta["packages"]:
        deps[p["name"]] = {d["name"] for d in p["dependencies"] if d["name"] in names and d.get("kind") in (None, "build")}
    errors = []
    for crate, ds in deps.items():
        if crate not in ALLOWED:
            errors.append(f"{crate}: not listed in ARCHITECTURE.md / .ci/check_layers.py")
            continue
        allowed = ALLOWED[crate]
        if allowed is None:
            allowed = names - {"tlo2m-cli", crate}
        for d in sorted(ds - allowed):
            errors.append(f"{crate} must not depend on {d}")
    for crate, banned in FORBIDDEN_TRANSITIVE.items():
        seen, stack = set(), [crate]
        while stack:
            for d in deps.get(stack.pop(), ()):
                if d not in seen:
                    seen.add(d)
                    stack.append(d)
        for b in sorted(banned & seen):
            errors.append(f"{crate} reaches {b} (transitively): the agent could read ground truth")
    for e in errors:
        print(f"layering: {e}", file=sys.stderr)
    print(f"layering: {len(deps)} crates checked, {len(errors)} violations")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
