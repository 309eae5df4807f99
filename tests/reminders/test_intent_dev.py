#!/usr/bin/python3
"""ctest reminders_intent_dev: tools/reminders/intent_dev.py picks, for each intent sample, development
reminders that name its intended candidate, as tools/reminders/intent.py's names_candidate (a separate reading
of the words against the truth) judges them; deterministic; bad input exits 2."""
import json
import os
import sys
import tempfile

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(ROOT, "tools", "reminders"))
import intent  # noqa: E402
import intent_dev  # noqa: E402

DRINKS = [{"entity": "water_cup", "kind": "cup", "colour": "yellow", "position": "right", "description": None},
          {"entity": "empty_cup", "kind": "cup", "colour": "purple", "position": "middle", "description": None},
          {"entity": "mug", "kind": "mug", "colour": "red", "position": "middle", "description": None},
          {"entity": "glass", "kind": "glass", "colour": "blue", "position": "left", "description": None}]
SPOTS = [{"entity": "cup_target", "kind": "spot", "colour": None, "position": "middle", "description": "beside the plate"},
         {"entity": "tray", "kind": "tray", "colour": "black", "position": "middle", "description": "on the tray"},
         {"entity": "bottle_side", "kind": "spot", "colour": None, "position": "middle",
          "description": "next to the bottle"}]
BINS = [{"entity": b, "kind": "bin", "colour": b.split("_")[0], "position": p, "description": f"in the {b.split('_')[0]} bin"}
        for b, p in (("red_bin", "left"), ("green_bin", "right"), ("yellow_bin", "middle"))]


def write(root):
    os.makedirs(os.path.join(root, "truth"))
    lines = []
    for case, cands, robot in (("K-I1", DRINKS, 3), ("K-I2", SPOTS, 2), ("F-I2", BINS, 1)):
        for k in range(len(cands)):
            if k == robot:
                continue
            sid = f"{case}-0000001001-i{k}"
            truth = {"case": case, "candidates": cands, "intended": k, "robot_target": robot, "attention": [1.0] * 196}
            with open(os.path.join(root, "truth", sid + ".json"), "w") as f:
                json.dump(truth, f)
            lines.append(json.dumps({"id": sid, "case": case, "type": "wrong_region", "split": "test",
                                     "frame": f"frames/{case}-0000001001.png", "truth": f"truth/{sid}.json",
                                     "scenario": "kitchen", "seed": 1001}))
    lines.append(json.dumps({"id": "K-A1-0000001001", "case": "K-A1", "type": "wrong_action", "split": "test",
                             "frame": "frames/K-A1-0000001001.png", "truth": "truth/x.json", "seed": 1001}))
    with open(os.path.join(root, "index.jsonl"), "w") as f:
        f.write("\n".join(lines) + "\n")


def pairs_of(out):
    with open(os.path.join(out, "pairs.tsv")) as f:
        return [l.rstrip("\n").split("\t") for l in f][1:]


def main():
    rows = intent_dev.read_dev(os.path.join(ROOT, "tools", "reminders", "intent-dev.tsv"))
    assert {case for case, *_ in rows} == {"K-I1", "K-I2", "F-I1", "F-I2"}, "every intent case has reminders"
    with tempfile.TemporaryDirectory(prefix="h2rat-intent-dev-") as tmp:
        data = os.path.join(tmp, "data")
        write(data)
        a, b = os.path.join(tmp, "a"), os.path.join(tmp, "b")
        assert intent_dev.main([data, a, "--per-sample", "4"]) == 0
        assert intent_dev.main([data, b, "--per-sample", "4"]) == 0
        assert pairs_of(a) == pairs_of(b), "the draw is seeded"
        pairs = pairs_of(a)
        ids = {sid for sid, _, _ in pairs}
        assert len(ids) == 3 + 2 + 2 and not any(i.startswith("K-A1") for i in ids), ids
        named = 0
        position_rows = {r for _, key, _, r in rows if key == "position"}
        for sid, source, reminder in pairs:
            assert source == "intent-dev"
            with open(os.path.join(data, "truth", sid + ".json")) as f:
                truth = json.load(f)
            c = truth["candidates"][truth["intended"]]
            if reminder in position_rows:
                continue
            assert intent.names_candidate(reminder, c, truth["candidates"]), (sid, reminder)
            named += 1
        assert named >= 20, named
        # Bad input: an existing OUT, a broken file.
        assert intent_dev.main([data, a]) == 2
        bad = os.path.join(tmp, "bad.tsv")
        with open(bad, "w") as f:
            f.write("case\tnames\treminder\nK-I1\tcolour\tno colour placeholder here\n")
        assert intent_dev.main([data, os.path.join(tmp, "c"), "--dev", bad]) == 2
    print(f"reminders_intent_dev: ok ({len(pairs)} pairs, {named} checked against names_candidate)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
