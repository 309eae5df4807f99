#!/usr/bin/python3
"""Do the features carry what the words name? A linear probe of the intent candidates' attributes.

    /usr/bin/python3 tools/train/probe_attributes.py TRAIN_DIR TEST_DIR [--features TAG] [--json]

For every intent frame (K-I1, K-I2, F-I1, F-I2; docs/dataset-format.md, "candidates") each candidate becomes
one example: its truth map (normalised to sum 1) weights the frame's 196 regions, giving

  - pool5: the weighted mean of the cached VGG16 pool5 features (512 channels, DIR/features/TAG), what the
    head sees;
  - colour: the same weighting of a per-region colour descriptor computed here from the frame (the share of
    the region's 32 x 32 pixels in each of 18 hue bins among saturated pixels, plus white, black, grey and
    strongly saturated shares: 22 numbers).

A ridge classifier (standardised inputs, one-vs-rest least squares, lambda 1) is fitted on TRAIN_DIR's
candidates and scored on TEST_DIR's (fresh scene seeds) for each attribute a reminder can name: colour, kind
and position. Chance is the share of the most common label among the test candidates. Why: a reminder such
as "the yellow one" can only steer the attention to a candidate whose features differ in yellowness; when
pool5 does not, no training of the head will, and the fix lies in what the head is given.

The probe is fitted on TRAIN_DIR's split-train samples and scored on TEST_DIR's split-test ones: the same
directory, or two cut by tools/train/subset_dataset.py (each with its own cache). Exit status 2 with a
message on bad data.
"""
import argparse
import collections
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dataset  # noqa: E402

HUE_BINS = 18           # OpenCV hue is 0..179: bins of 10 (20 degrees); the table's tan and a yellow cup differ
SATURATED, DARK, BRIGHT = 40, 50, 170  # OpenCV 0..255 thresholds on S and V
STRONG = 120
ATTRIBUTES = ("colour", "kind", "position")


def colour_descriptor(path):
    """[196, 22] per-region colour shares of the frame at PATH (resized to 448 x 448 like the trunk's input)."""
    import cv2
    bgr = cv2.imread(path, cv2.IMREAD_COLOR)
    if bgr is None:
        raise dataset.DatasetError(f"{path}: not a readable image")
    if bgr.shape[:2] != (448, 448):
        bgr = cv2.resize(bgr, (448, 448), interpolation=cv2.INTER_AREA)
    hsv = cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)
    cells = hsv.reshape(14, 32, 14, 32, 3).transpose(0, 2, 1, 3, 4).reshape(196, 1024, 3)
    h, s, v = cells[..., 0].astype(np.int32), cells[..., 1], cells[..., 2]
    chroma = (s >= SATURATED) & (v >= DARK)
    bins = np.minimum(h * HUE_BINS // 180, HUE_BINS - 1)
    out = np.zeros((196, HUE_BINS + 4), np.float32)
    for b in range(HUE_BINS):
        out[:, b] = ((bins == b) & chroma).mean(1)
    grey = ~chroma
    out[:, HUE_BINS] = (grey & (v > BRIGHT)).mean(1)
    out[:, HUE_BINS + 1] = (grey & (v < DARK)).mean(1)
    out[:, HUE_BINS + 2] = (grey & (v >= DARK) & (v <= BRIGHT)).mean(1)
    out[:, HUE_BINS + 3] = (chroma & (s >= STRONG)).mean(1)
    return out


def candidates(directory, split, tag):
    """(case, attributes, pool5 vector, colour vector) of every candidate of the split's intent frames."""
    samples = [s for s in dataset.load_index(directory) if dataset.is_intent_case(s.case) and s.split == split]
    cache = dataset.FeatureCache.open(directory, tag)
    out, seen = [], set()
    for s in samples:
        if s.frame in seen:
            continue  # one frame, several samples (one per intended candidate): the candidates once
        seen.add(s.frame)
        truth = dataset.intent_truth(directory, s)
        pool5 = cache.rows[cache.rows_for([s.frame])[0]].astype(np.float32)
        colour = colour_descriptor(os.path.join(directory, s.frame))
        for c in truth.get("candidates", []):
            weight = np.asarray(c["attention"], np.float32)
            if weight.sum() <= 0:
                continue
            weight /= weight.sum()
            out.append((s.case, {a: c.get(a) for a in ATTRIBUTES}, weight @ pool5, weight @ colour))
    return out


def ridge_accuracy(train_x, train_y, test_x, test_y, lam=1.0):
    labels = sorted(set(train_y))
    index = {y: i for i, y in enumerate(labels)}
    mu, sd = train_x.mean(0), train_x.std(0) + 1e-6
    a, b = (train_x - mu) / sd, (test_x - mu) / sd
    y = np.eye(len(labels))[[index[t] for t in train_y]]
    w = np.linalg.solve(a.T @ a + lam * np.eye(a.shape[1]), a.T @ y)
    predicted = [labels[k] for k in (b @ w).argmax(1)]
    return float(np.mean([p == t for p, t in zip(predicted, test_y)]))


def probe(train, test):
    rows = []
    for case in sorted({c for c, *_ in train}):
        for attribute in ATTRIBUTES:
            tr = [x for x in train if x[0] == case and x[1][attribute] is not None]
            te = [x for x in test if x[0] == case and x[1][attribute] is not None]
            ytr = [x[1][attribute] for x in tr]
            keep = [i for i, x in enumerate(te) if x[1][attribute] in set(ytr)]
            if len(set(ytr)) < 2 or not keep:
                continue  # one value only (every F-I1 candidate is a gear, spots have no colour)
            yte = [te[i][1][attribute] for i in keep]
            row = {"case": case, "attribute": attribute, "values": len(set(ytr)), "train": len(tr),
                   "test": len(keep), "chance": collections.Counter(yte).most_common(1)[0][1] / len(yte)}
            for name, k in (("pool5", 2), ("colour", 3)):
                xtr = np.stack([x[k] for x in tr])
                xte = np.stack([te[i][k] for i in keep])
                row[name] = ridge_accuracy(xtr, ytr, xte, yte)
            rows.append(row)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("train_dir")
    ap.add_argument("test_dir")
    ap.add_argument("--features", help="feature cache tag (default: the only one there)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    try:
        train = candidates(args.train_dir, "train", args.features)
        test = candidates(args.test_dir, "test", args.features)
    except (dataset.DatasetError, OSError, KeyError, ValueError) as e:
        print(f"probe_attributes: {e}", file=sys.stderr)
        return 2
    if not train or not test:
        print("probe_attributes: no intent candidates in one of the two parts", file=sys.stderr)
        return 2
    rows = probe(train, test)
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'case':6} {'attribute':9} {'values':>6} {'train':>6} {'test':>6} {'chance':>7} {'pool5':>7} {'colour':>7}")
    for r in rows:
        print(f"{r['case']:6} {r['attribute']:9} {r['values']:6d} {r['train']:6d} {r['test']:6d} {r['chance']:7.3f} "
              f"{r['pool5']:7.3f} {r['colour']:7.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
