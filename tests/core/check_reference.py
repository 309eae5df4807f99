#!/usr/bin/python3
"""The committed parity fixtures are exactly what tools/reference/make_reference.py produces now.

Regenerates them into a temporary directory and compares: the model and feature files byte for byte, the
reference outputs (tokens, ids, flags exactly; numbers to 1e-12 relative, allowing for a different BLAS). A
failure means the fixtures are stale (the tool, the PyTorch module or the Python tokenizer changed): rerun
    /usr/bin/python3 tools/reference/make_reference.py
    /usr/bin/python3 tools/reference/make_reference.py --variant context --out tests/core/fixtures/context
and commit tests/core/fixtures.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FIXTURES = os.path.join(ROOT, "tests", "core", "fixtures")


def same(a, b, path="outputs"):
    if isinstance(a, float) or isinstance(b, float):
        if not math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-300):
            raise AssertionError(f"{path}: {a!r} != {b!r}")
    elif isinstance(a, dict):
        if set(a) != set(b):
            raise AssertionError(f"{path}: keys differ: {sorted(set(a) ^ set(b))}")
        for k in a:
            same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        if len(a) != len(b):
            raise AssertionError(f"{path}: lengths {len(a)} != {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]")
    elif a != b:
        raise AssertionError(f"{path}: {a!r} != {b!r}")


VARIANTS = (("paper", FIXTURES), ("context", os.path.join(FIXTURES, "context")))


def check(variant, fixtures):
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([sys.executable, os.path.join(ROOT, "tools", "reference", "make_reference.py"), "--out", out,
                        "--variant", variant], check=True, stdout=subprocess.DEVNULL)
        for name in ("reference_model.safetensors", "reference_features.safetensors"):
            with open(os.path.join(out, name), "rb") as f, open(os.path.join(fixtures, name), "rb") as g:
                if f.read() != g.read():
                    raise AssertionError(f"{variant}: {name} differs from a fresh run of make_reference.py")
        with open(os.path.join(out, "reference_outputs.json")) as f, \
                open(os.path.join(fixtures, "reference_outputs.json")) as g:
            fresh, committed = json.load(f), json.load(g)
        fresh.pop("torch", None), committed.pop("torch", None)
        same(fresh, committed, variant)


def main():
    for variant, fixtures in VARIANTS:
        check(variant, fixtures)
    print("fixtures match a fresh run of tools/reference/make_reference.py (variants paper and context)")


if __name__ == "__main__":
    main()
