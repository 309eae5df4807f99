#!/usr/bin/python3
"""Picks the shipped model's regression cases (tests/model): per type and scenario, the first TEST-split
samples that the model, in PyTorch on the dataset's cached features, answers with the right type and with its
layer-2 attention peak inside the human region H (truth >= 0.5 x max) for both of the sample's reminders.
Per intent case (K-I1 ...), the first test frame on which two reminders naming two different candidates are
both answered so: the same frame twice, with two answers that must follow the words (the test fails if the
attention stays on one candidate). Copies their frames and writes the TSV the C++ test reads.

    /usr/bin/python3 tools/train/make_regression_cases.py DIR --model models/h2rat-jaco.safetensors \\
        --out tests/model [--per-group 1]

OUT/regression_cases.tsv: header `frame case type reminder human_regions`, one line per reminder,
human_regions = the regions of H as comma-separated indices (row * 14 + col). OUT/frames/<sample id>.png.
"""
import argparse
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import torch  # noqa: E402

import dataset  # noqa: E402
from h2rat_py import model as h2m  # noqa: E402
from h2rat_py import text  # noqa: E402


def answer(net, info, features, reminder):
    vocab = {w: i for i, w in enumerate(info["vocabulary"])}
    toks = text.tokenize(reminder)
    if not toks:
        return None
    ids = torch.tensor([text.encode(toks, vocab)])
    out = net(ids, torch.tensor([len(toks)]), torch.from_numpy(features[None].astype(np.float32)), info["border"])
    return int(out["probabilities"][0].argmax()), out["attention"][1][0].numpy(), float(out["probabilities"][0].max())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("directory")
    ap.add_argument("--model", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--per-group", type=int, default=1, help="samples per (type, scenario)")
    ap.add_argument("--features", help="feature cache tag (default: the only one)")
    ap.add_argument("--min-probability", type=float, default=0.9, help="only confident answers (stable across backends)")
    a = ap.parse_args()
    net, info = h2m.load_model(a.model)
    net.eval()
    every = dataset.load_index(a.directory)
    pairs = dataset.load_or_make_pairs(a.directory, every)
    samples = [s for s in every if s.split == "test"]
    by_sample = {}
    for sid, _, reminder in pairs:
        by_sample.setdefault(sid, []).append(reminder)
    cache = dataset.FeatureCache.open(a.directory, a.features)
    chosen, count = [], {}

    def passes(s, reminder, human, feats):
        r = answer(net, info, feats, reminder)
        return r is not None and r[0] == s.type_index and int(np.argmax(r[1])) in set(human) and \
            r[2] >= a.min_probability

    def human_of(s):
        truth = np.asarray(dataset.load_truth(a.directory, s)["attention"], np.float64)
        return np.flatnonzero(truth >= 0.5 * truth.max())

    with torch.no_grad():
        intent_frames = {}
        for s in samples:
            if dataset.is_intent_case(s.case) and s.id in by_sample:
                intent_frames.setdefault(s.frame, []).append(s)
        for frame, group in intent_frames.items():
            case = group[0].case
            if count.get(case, 0) >= a.per_group or len(group) < 2:
                continue
            feats = np.asarray(cache.rows[cache.row_of[frame]])
            found = []
            for s in group:
                human = human_of(s)
                if any(set(human) & set(h) for _, _, h in found):
                    continue
                reminder = next((r for r in by_sample[s.id] if passes(s, r, human, feats)), None)
                if reminder is not None:
                    found.append((s, [reminder], human))
                if len(found) == 2:
                    break
            if len(found) == 2:
                chosen += found
                count[case] = count.get(case, 0) + 1
        for s in samples:
            if dataset.is_intent_case(s.case):
                continue
            group = (s.type_index, s.scenario)
            if count.get(group, 0) >= a.per_group or s.id not in by_sample:
                continue
            human = human_of(s)
            feats = np.asarray(cache.rows[cache.row_of[s.frame]])
            rows = list(by_sample[s.id])
            if all(passes(s, reminder, human, feats) for reminder in rows):
                chosen.append((s, rows, human))
                count[group] = count.get(group, 0) + 1
    os.makedirs(os.path.join(a.out, "frames"), exist_ok=True)
    with open(os.path.join(a.out, "regression_cases.tsv"), "w", encoding="utf-8") as f:
        f.write("frame\tcase\ttype\treminder\thuman_regions\n")
        for s, rows, human in chosen:
            # An intent frame is shared by its candidates' samples: named after the frame, copied once.
            name = os.path.basename(s.frame) if dataset.is_intent_case(s.case) else s.id + os.path.splitext(s.frame)[1]
            shutil.copyfile(os.path.join(a.directory, s.frame), os.path.join(a.out, "frames", name))
            for reminder in rows:
                f.write(f"{name}\t{s.case}\t{h2m.CLASSES[s.type_index]}\t{reminder}\t{','.join(map(str, human))}\n")
    print(f"make_regression_cases: {len(chosen)} samples ({sum(len(r) for _, r, _ in chosen)} reminders) -> {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
