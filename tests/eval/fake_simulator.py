#!/usr/bin/python3
"""A stand-in for `h2rat_sim generate` in the h2rat_eval fresh-frames test: writes the dataset layout of
docs/dataset-format.md from the committed frames in tests/model/frames (one per case there), without physics.
Only `generate --out DIR --per-case N --seed S` is understood. The test edits a copy of this file to play a
rebuilt simulator: h2rat_eval fingerprints the program's bytes."""
import json
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FRAMES = os.path.join(HERE, "..", "model", "frames")
TYPES = {"A": "wrong_action", "P": "wrong_pose", "R": "wrong_region", "S": "wrong_spatial_relation"}


def main(argv):
    if len(argv) < 1 or argv[0] != "generate":
        print("fake_simulator: only 'generate' is understood", file=sys.stderr)
        return 2
    args = dict(zip(argv[1::2], argv[2::2]))
    out, per_case, seed = args["--out"], int(args["--per-case"]), int(args["--seed"])
    os.makedirs(os.path.join(out, "frames"), exist_ok=True)
    os.makedirs(os.path.join(out, "truth"), exist_ok=True)
    attention = [0.0] * 196
    attention[100] = attention[101] = 0.5
    index = []
    for name in sorted(os.listdir(FRAMES)):
        case = name[:4]
        for k in range(per_case):
            sid = f"{case}-{seed + k:010d}"
            shutil.copyfile(os.path.join(FRAMES, name), os.path.join(out, "frames", sid + ".png"))
            truth = {"case": case, "seed": seed + k, "type": TYPES[case[2]], "attention": attention,
                     "boxes": [{"name": "thing", "box": [100, 100, 120, 120]}],
                     "scenario": "kitchen" if case[0] == "K" else "factory"}
            with open(os.path.join(out, "truth", sid + ".json"), "w") as f:
                json.dump(truth, f)
            index.append({"id": sid, "case": case, "type": truth["type"], "split": "test",
                          "frame": f"frames/{sid}.png", "truth": f"truth/{sid}.json",
                          "scenario": truth["scenario"], "seed": seed + k})
    with open(os.path.join(out, "index.jsonl"), "w") as f:
        f.writelines(json.dumps(e) + "\n" for e in index)
    with open(os.path.join(out, "generate-calls.log"), "a") as f:
        f.write("generate\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
