#!/usr/bin/env python3
"""ctest sim_generate: `h2rat_sim generate` end to end on a few cases.

Checks the dataset layout of docs/dataset-format.md (index, frames, truth, the split by seed), that two
workers write exactly the frames one worker writes (a sample depends on its case and seed only, not on
which worker claimed it), that an interrupted run resumes by making only the missing samples, and that bad
arguments exit 2 with a message.

    test_generate.py H2RAT_SIM
"""
import json
import os
import subprocess
import sys
import tempfile

CASES = ["K-A1", "K-S2", "F-R1"]
PER_CASE = 2
SEED = 40


def run(sim, *args):
    return subprocess.run([sim, "generate", *args], capture_output=True, text=True, timeout=600)


def generate(sim, out, workers):
    args = ["--out", out, "--per-case", str(PER_CASE), "--seed", str(SEED), "--workers", str(workers)]
    for c in CASES:
        args += ["--case", c]
    r = run(sim, *args)
    if r.returncode != 0:
        raise AssertionError(f"generate --workers {workers} exited {r.returncode}: {r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def check_layout(out):
    with open(os.path.join(out, "index.jsonl")) as f:
        index = [json.loads(line) for line in f]
    assert len(index) == len(CASES) * PER_CASE, f"index has {len(index)} lines"
    for entry in index:
        assert entry["case"] in CASES, entry
        expected_split = "test" if (entry["seed"] - SEED) % 2 == 1 else "train"
        assert entry["split"] == expected_split, entry
        assert read_bytes(os.path.join(out, entry["frame"]))[:8] == b"\x89PNG\r\n\x1a\n", entry["frame"]
        with open(os.path.join(out, entry["truth"])) as f:
            truth = json.load(f)
        assert truth["case"] == entry["case"] and truth["seed"] == entry["seed"], (truth["case"], entry)
        att = truth["attention"]
        assert len(att) == 196 and min(att) >= 0 and abs(sum(att) - 1) < 1e-6, entry["id"]
        assert truth["boxes"], entry["id"]
    return index


def main():
    sim = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="h2rat-generate-") as tmp:
        one, two = os.path.join(tmp, "one"), os.path.join(tmp, "two")
        summary = generate(sim, two, 2)
        assert summary["samples"] == len(CASES) * PER_CASE and summary["failed"] == 0, summary
        index = check_layout(two)
        generate(sim, one, 1)
        for entry in index:
            assert read_bytes(os.path.join(one, entry["frame"])) == read_bytes(os.path.join(two, entry["frame"])), \
                f"{entry['id']}: one worker and two workers wrote different frames"

        # Resume: remove one sample's truth (as if killed before it was renamed into place).
        victim = index[3]
        frame_before = read_bytes(os.path.join(two, victim["frame"]))
        os.remove(os.path.join(two, victim["truth"]))
        summary = generate(sim, two, 2)
        assert summary["already_complete"] == len(index) - 1 and summary["generated"] == 1, summary
        assert read_bytes(os.path.join(two, victim["frame"])) == frame_before, "the resumed sample differs"
        check_layout(two)

        for bad, needle in ((["--per-case", "0"], "--per-case"), (["--per-case", "1", "--case", "X-Y9"], "--case"),
                            (["--per-case", "1", "--workers", "0"], "--workers")):
            r = run(sim, "--out", os.path.join(tmp, "bad"), "--seed", "1", *bad)
            assert r.returncode == 2 and needle in r.stderr, (bad, r.returncode, r.stderr)
    print("sim_generate: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
