#!/usr/bin/env python3
"""ctest sim_intent_dataset: `h2rat_sim generate --with-intent` writes one frame per intent case and seed with
one sample per candidate the robot is not going for (the split rule of the standard cases: odd k is test),
and tools/train/make_pairs.py gives those samples reminders (tools/reminders/intent.py) that name the intended
candidate, checked against the truth's own words: at least 90 % of them, and never only the robot's target.

    test_intent_dataset.py H2RAT_SIM    (run from the source root)
"""
import collections
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join("tools", "reminders"))
import intent  # noqa: E402

INTENT = ("K-I1", "K-I2", "F-I1", "F-I2")


def main():
    sim = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="h2rat-intent-data-") as tmp:
        out = os.path.join(tmp, "data")
        cmd = [sim, "generate", "--out", out, "--per-case", "4", "--seed", "1000", "--with-intent",
               "--case", "K-A1"] + sum((["--case", c] for c in INTENT), [])
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=1200)
        assert r.returncode == 0, r.stderr[-2000:]
        index = [json.loads(line) for line in open(os.path.join(out, "index.jsonl"))]
        frames = collections.defaultdict(list)
        for e in index:
            frames[(e["case"], e["frame"])].append(e)
        for (case, frame), samples in frames.items():
            if case not in INTENT:
                assert len(samples) == 1, (case, frame)
                continue
            truths = [json.load(open(os.path.join(out, e["truth"]))) for e in samples]
            first = truths[0]
            n, robot = len(first["candidates"]), first["robot_target"]
            shown = [k for k in range(n) if k != robot and first["candidates"][k]["target_pixels"] > 0]
            assert sorted(t["intended"] for t in truths) == shown, (frame, n, robot)
            for t in truths:
                assert sum(t["attention"]) > 0, (frame, t["intended"])  # never an empty truth to train on
            for e, t in zip(samples, truths):
                assert e["id"].endswith(f"-i{t['intended']}"), e["id"]
                assert t["attention"] == t["candidates"][t["intended"]]["attention"]
                assert t["candidates"] == first["candidates"] and t["robot_target"] == robot
                assert e["split"] == ("test" if (e["seed"] - 1000) % 2 == 1 else "train")
        assert {c for c, _ in frames} == set(INTENT) | {"K-A1"}, sorted(frames)
        # K-I1 on seed 1350: the arm hides the mug (an empty map), which must get no sample.
        hidden = os.path.join(tmp, "hidden")
        r = subprocess.run([sim, "generate", "--out", hidden, "--per-case", "1", "--seed", "1350", "--case", "K-I1"],
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        hidden_index = [json.loads(line) for line in open(os.path.join(hidden, "index.jsonl"))]
        hidden_truths = [json.load(open(os.path.join(hidden, e["truth"]))) for e in hidden_index]
        unseen = [k for k, c in enumerate(hidden_truths[0]["candidates"]) if c["target_pixels"] == 0]
        assert unseen, "K-I1 seed 1350 no longer hides a candidate: pick another seed for this check"
        assert not set(unseen) & {t["intended"] for t in hidden_truths}, (unseen, [t["intended"] for t in hidden_truths])
        assert len(hidden_index) == len(hidden_truths[0]["candidates"]) - 1 - len(unseen), hidden_index

        r = subprocess.run(["/usr/bin/python3", "tools/train/make_pairs.py", out, "--per-sample", "12"],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr[-2000:]
        by_id = {e["id"]: e for e in index}
        named = total = robot_only = 0
        per_case = collections.Counter()
        with open(os.path.join(out, "pairs.tsv"), encoding="utf-8") as f:
            next(f)
            for line in f:
                sid, source, reminder = line.rstrip("\n").split("\t")
                e = by_id[sid]
                if e["case"] not in INTENT:
                    assert source == "generator", source
                    continue
                assert source == "intent-generator", source
                t = json.load(open(os.path.join(out, e["truth"])))
                cands = t["candidates"]
                meant = intent.names_candidate(reminder, cands[t["intended"]], cands)
                named += meant
                robot_only += (not meant) and intent.names_candidate(reminder, cands[t["robot_target"]], cands)
                total += 1
                per_case[e["case"]] += 1
        share = named / total
        print(f"intent reminders naming the intended candidate: {named}/{total} = {share:.3f} "
              f"({dict(per_case)}); naming only the robot's target: {robot_only}")
        assert share >= 0.90, share
        assert robot_only <= 0.01 * total, robot_only
    print("sim_intent_dataset: ok")


if __name__ == "__main__":
    main()
