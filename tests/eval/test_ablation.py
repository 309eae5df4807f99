#!/usr/bin/env python3
"""ctest eval_ablation: `h2rat_eval --ablate` scores each pair with its own reminder, with "stop" and with a
reminder of another case of the same scene, for all, standard and intent cases apart. Checked against
independent runs of h2rat_eval itself: the "own" row equals the headline of a plain run, the "neutral" row
equals a plain run whose reminders are all "stop", the gain is their difference, and the shuffled draw is the
same on every run with the same seed. "peak_in_human_region" is checked on two truths that split the regions
between them (two regions, and every other one): each pair's most attended region lies in exactly one of
them, so the two shares add up to 1.

    test_ablation.py H2RAT_EVAL H2RAT_EXTRACT    (run from the source root; needs the trunk and the shipped model)

The frames are encoded once (h2rat_extract) and every run reads that cache: the trunk is the slow part, and
under the sanitizers six encodings of the same frames took longer than the test's limit.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
FRAMES = os.path.join(HERE, "..", "model", "frames")
TYPES = {"A": "wrong_action", "P": "wrong_pose", "R": "wrong_region", "S": "wrong_spatial_relation",
         "I": "wrong_region"}
REMINDERS = {
    "K-A2": ["careful, the water is spilling", "hold the cup upright"],
    "K-P1": ["turn your hand, the fingers won't close", "your grip is rotated"],
    "K-R1": ["not that one, the water cup", "wrong cup"],
    "K-S1": ["I can't reach it there", "put it closer to me"],
    "K-I1": ["no, the other cup", "the red one, not that"],
    "F-A1": ["lift the gear, don't push it", "you're sliding it"],
    "F-P1": ["your gripper is tilted", "straighten the hand"],
    "F-R2": ["nothing there, wrong spot", "there's no gear there"],
    "F-S1": ["not the green bin", "that goes in the red bin"],
}


def two_regions():
    attention = [0.0] * 196
    attention[100] = attention[101] = 0.5
    return attention


def write_dataset(root, attention=None):
    """The committed frames as a dataset (docs/dataset-format.md), plus one frame labelled as an intent case."""
    os.makedirs(os.path.join(root, "frames"))
    os.makedirs(os.path.join(root, "truth"))
    names = sorted(os.listdir(FRAMES))
    entries = [(n[:4], n) for n in names] + [("K-I1", next(n for n in names if n.startswith("K-R1")))]
    attention = attention or two_regions()
    with open(os.path.join(root, "index.jsonl"), "w") as index:
        for k, (case, name) in enumerate(entries):
            sid = f"{case}-{k:010d}"
            shutil.copyfile(os.path.join(FRAMES, name), os.path.join(root, "frames", sid + ".png"))
            scenario = "kitchen" if case[0] == "K" else "factory"
            truth = {"case": case, "seed": k, "type": TYPES[case[2]], "attention": attention,
                     "boxes": [{"name": "thing", "box": [100, 100, 120, 120]}], "scenario": scenario}
            with open(os.path.join(root, "truth", sid + ".json"), "w") as f:
                json.dump(truth, f)
            index.write(json.dumps({"id": sid, "case": case, "type": truth["type"], "split": "test",
                                    "frame": f"frames/{sid}.png", "truth": f"truth/{sid}.json",
                                    "scenario": scenario, "seed": k}) + "\n")


def write_reminders(path, neutral=False):
    with open(path, "w") as f:
        f.write("case\treminder\n")
        for case, texts in REMINDERS.items():
            for t in texts:
                f.write(f"{case}\t{'stop' if neutral else t}\n")


def evaluate(evaluator, data, reminders, *extra):
    cmd = [evaluator, data, "--split", "all", "--reminders", reminders, "--model", "models/h2rat-jaco.safetensors",
           "--json", *extra]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, (cmd, r.stderr[-2000:])
    return json.loads(r.stdout)


def extract(extractor, data):
    r = subprocess.run([extractor, data], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, (extractor, r.stderr[-2000:])


def close(a, b):
    return abs(a - b) < 1e-9


def main():
    evaluator, extractor = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory(prefix="h2rat-ablation-") as tmp:
        data = os.path.join(tmp, "data")
        write_dataset(data)
        extract(extractor, data)
        own_tsv, stop_tsv = os.path.join(tmp, "own.tsv"), os.path.join(tmp, "stop.tsv")
        write_reminders(own_tsv)
        write_reminders(stop_tsv, neutral=True)

        plain = evaluate(evaluator, data, own_tsv)
        stop = evaluate(evaluator, data, stop_tsv)
        ablated = evaluate(evaluator, data, own_tsv, "--ablate")
        again = evaluate(evaluator, data, own_tsv, "--ablate")
        assert "ablation" not in plain, "--ablate is off by default"
        # With no --features, the cache just made is found and read, whatever its tag (some name the algorithm).
        tags = [n[:-5] for n in os.listdir(os.path.join(data, "features")) if n.endswith(".json")]
        assert len(tags) == 1 and plain["features"].startswith(f"cache {tags[0]} "), (tags, plain["features"])
        ab = ablated["ablation"]
        pairs = sum(len(t) for t in REMINDERS.values())
        for wording in ("own", "neutral", "shuffled"):
            assert ab[wording]["pairs"] == pairs, (wording, ab[wording]["pairs"], pairs)
        assert ab["neutral_reminder"] == "stop"
        assert ab["shuffled_unavailable"] == 0, ab["shuffled_unavailable"]
        for key in ("type_accuracy", "attention_accuracy"):
            assert close(ab["own"][key], plain[key]), (key, ab["own"][key], plain[key])
            assert close(ab["neutral"][key], stop[key]), (key, ab["neutral"][key], stop[key])
        assert close(ab["language_gain"]["type"], ab["own"]["type_accuracy"] - ab["neutral"]["type_accuracy"])
        assert close(ab["language_gain"]["attention"],
                     ab["own"]["attention_accuracy"] - ab["neutral"]["attention_accuracy"])
        for t, row in ab["own"]["per_type"].items():
            assert close(row["type_accuracy"], plain["per_type"][t]["type_accuracy"]), t
        # Standard and intent cases apart: the intent frame's two pairs, the rest standard.
        assert ab["intent"]["own"]["pairs"] == 2, ab["intent"]
        assert ab["standard"]["own"]["pairs"] == pairs - 2, ab["standard"]
        assert set(ab["intent"]["own"]["per_type"]) == {"wrong_region"}
        # The shuffled draw is seeded: the same on every run.
        assert again["ablation"] == ab, "the shuffled reminders differ between runs with the same seed"
        # The most attended region is in H (two regions) or in its complement, never both, never neither.
        rest = os.path.join(tmp, "rest")
        write_dataset(rest, [0.0 if x else 1.0 for x in two_regions()])
        shutil.copytree(os.path.join(data, "features"), os.path.join(rest, "features"))  # same ids, same frames
        complement = evaluate(evaluator, rest, own_tsv, "--ablate")["ablation"]
        for group in ("own", "neutral"):
            p, q = ab[group]["peak_in_human_region"], complement[group]["peak_in_human_region"]
            assert 0 <= p <= 1 and close(p + q, 1.0), (group, p, q)
        for group in ("standard", "intent"):
            p, q = ab[group]["own"]["peak_in_human_region"], complement[group]["own"]["peak_in_human_region"]
            assert close(p + q, 1.0), (group, p, q)
        print(f"ablation: own {ab['own']['type_accuracy']:.3f}/{ab['own']['attention_accuracy']:.3f}, "
              f"neutral {ab['neutral']['type_accuracy']:.3f}/{ab['neutral']['attention_accuracy']:.3f}, "
              f"shuffled {ab['shuffled']['type_accuracy']:.3f}/{ab['shuffled']['attention_accuracy']:.3f}")
    print("eval_ablation: ok")


if __name__ == "__main__":
    main()
