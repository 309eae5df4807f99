"""Shared set-up of the Python module's tests (run by ctest with Debian's /usr/bin/python3, see CMakeLists.txt).

ctest sets PYTHONPATH to the built module's folder and H2RAT_INFER to the built h2rat_infer; the working
directory is the source tree, so the engine finds models/h2rat-jaco.safetensors and third_party_weights/ there
as h2rat_infer does.
"""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(os.environ.get("H2RAT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
FRAMES = ROOT / "tests" / "model" / "frames"
INFER = os.environ.get("H2RAT_INFER", str(ROOT / "build" / "apps" / "h2rat_infer" / "h2rat_infer"))
# Fewer trunk threads than cores: the machines running the suite are shared.
THREADS = 2


def regression_cases():
    """(frame path, reminder): the first reminder of each committed frame in tests/model/regression_cases.tsv."""
    seen, cases = set(), []
    lines = (ROOT / "tests" / "model" / "regression_cases.tsv").read_text().splitlines()
    for line in lines[1:]:
        frame, _case, _type, reminder, _regions = line.split("\t")
        if frame not in seen:
            seen.add(frame)
            cases.append((FRAMES / frame, reminder))
    return cases


def run_infer(*args, stdin=None):
    """h2rat_infer with these arguments; its stdout as text (fails the test on a non-zero exit)."""
    result = subprocess.run([INFER, "--threads", str(THREADS), *args], input=stdin, capture_output=True, text=True,
                            cwd=ROOT, timeout=600)
    assert result.returncode == 0, f"h2rat_infer {' '.join(args)} exited {result.returncode}: {result.stderr}"
    return result.stdout


def infer_json(image, reminder):
    return json.loads(run_infer("--image", str(image), "--reminder", reminder, "--json"))


def infer_batch(requests):
    """h2rat_infer --batch on [(image, reminder), ...]: one answer dict per request, in order."""
    text = "".join(json.dumps({"image": str(i), "reminder": r}) + "\n" for i, r in requests)
    return [json.loads(line) for line in run_infer("--batch", stdin=text).splitlines()]


@pytest.fixture(scope="session")
def h2rat():
    import h2rat as module
    return module


@pytest.fixture(scope="session")
def engine(h2rat):
    """One engine for the session: the shipped model and the trunk, found as h2rat_infer finds them."""
    return h2rat.Engine(threads=THREADS)
