#!/usr/bin/python3
"""A SYNTHETIC dataset in h2rat's layout, for testing the pipeline (extract -> train -> eval) only.

    /usr/bin/python3 tools/train/make_synthetic_dataset.py --out /tmp/synth --per-case 4 --seed 1

It is NOT the simulator's data and a model trained on it is not a model of the robot: the frames are a
textured background with flat coloured shapes standing in for the cup, the gripper, the gear, the bins...
Each of the sixteen cases puts its attention truth on the shapes that the case's human looks at (the cases'
table), so a network can only score well on attention by reading the reminder and finding the named shape.
Reminders are not written: the pairs come from tools/reminders/generate.py (docs/dataset-format.md, rule 4).
Every case of a scenario has a sample on every frame of that scenario (so only the reminder tells the cases
apart), and scene seeds are split half train, half test.
"""
import argparse
import json
import os
import sys

import numpy as np

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(_HERE), "trunk"))
import png_io  # noqa: E402  (tools/trunk/png_io.py: numpy + zlib PNG writer)

SIZE = 448
GRID = 14
CELL = SIZE // GRID

# Stand-in objects: (shape, RGB colour, width range, height range) in pixels.
OBJECTS = {
    "kitchen": {
        "water_cup": ("ellipse", (220, 40, 40), (50, 70), (50, 70)),
        "empty_cup": ("ellipse", (240, 150, 150), (50, 70), (50, 70)),
        "bottle": ("rect", (40, 70, 220), (35, 45), (90, 120)),
        "plate": ("ellipse", (245, 245, 245), (90, 120), (60, 80)),
        "sink": ("rect", (120, 160, 170), (110, 140), (70, 90)),
        "hand": ("rect", (250, 170, 30), (50, 70), (40, 55)),
        "forearm": ("rect", (90, 90, 90), (120, 160), (30, 40)),
        "person": ("ellipse", (200, 150, 120), (90, 110), (120, 150)),
        "spot": ("rect", (150, 110, 60), (60, 80), (40, 50)),
    },
    "factory": {
        "gear_defective": ("ellipse", (230, 200, 30), (55, 70), (55, 70)),
        "gear_good": ("ellipse", (160, 160, 170), (55, 70), (55, 70)),
        "green_bin": ("rect", (40, 180, 60), (100, 130), (70, 90)),
        "red_bin": ("rect", (190, 40, 40), (100, 130), (70, 90)),
        "conveyor": ("rect", (60, 60, 70), (160, 220), (50, 60)),
        "hand": ("rect", (250, 130, 30), (50, 70), (40, 55)),
        "forearm": ("rect", (110, 110, 120), (120, 160), (30, 40)),
        "empty_area": ("rect", (200, 190, 170), (80, 100), (60, 80)),
    },
}

# What the person looks at in each case (the cases' table), as stand-in object names.
TARGETS = {
    "K-A1": ("water_cup", "hand"), "K-A2": ("water_cup",), "K-P1": ("hand",), "K-P2": ("forearm",),
    "K-R1": ("bottle",), "K-R2": ("hand", "sink"), "K-S1": ("water_cup", "spot"), "K-S2": ("water_cup", "plate"),
    "F-A1": ("gear_defective", "hand"), "F-A2": ("gear_defective",), "F-P1": ("hand",), "F-P2": ("forearm",),
    "F-R1": ("gear_good",), "F-R2": ("hand", "empty_area"), "F-S1": ("gear_defective", "green_bin"),
    "F-S2": ("gear_defective", "gear_good"),
}


def _cases():
    sys.path.insert(0, os.path.join(os.path.dirname(_HERE), "reminders"))
    import generate
    return {c: generate.case_info(c) for c in generate.CASE_IDS}


def background(rng, scenario):
    """Low-frequency colour noise (a bilinear blow-up of a coarse random grid) tinted per scenario."""
    base = np.array((170, 150, 120) if scenario == "kitchen" else (120, 125, 130), np.float32)
    coarse = rng.normal(0, 25, size=(8, 8, 3)).astype(np.float32)
    y = np.linspace(0, 7, SIZE)
    x = np.linspace(0, 7, SIZE)
    y0, x0 = np.floor(y).astype(int).clip(0, 6), np.floor(x).astype(int).clip(0, 6)
    fy, fx = (y - y0)[:, None, None], (x - x0)[None, :, None]
    c = coarse
    img = ((1 - fy) * (1 - fx) * c[y0][:, x0] + (1 - fy) * fx * c[y0][:, x0 + 1]
           + fy * (1 - fx) * c[y0 + 1][:, x0] + fy * fx * c[y0 + 1][:, x0 + 1])
    img += base + rng.normal(0, 6, size=img.shape)
    return img


def shape_mask(kind, box):
    x0, y0, x1, y1 = box
    yy, xx = np.mgrid[0:SIZE, 0:SIZE]
    if kind == "rect":
        return (xx >= x0) & (xx < x1) & (yy >= y0) & (yy < y1)
    cx, cy, rx, ry = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2
    return ((xx + 0.5 - cx) / rx) ** 2 + ((yy + 0.5 - cy) / ry) ** 2 <= 1


def place(rng, objects, tries=400, restarts=50):
    """Non-overlapping boxes (8 px apart) for every object, largest first (so they fit), from scratch again
    when one does not fit."""
    for _ in range(restarts):
        boxes = _place_once(rng, objects, tries)
        if boxes is not None:
            return boxes
    raise RuntimeError("could not place the objects; the scene is too crowded")


def _place_once(rng, objects, tries):
    boxes = {}
    for name in sorted(objects, key=lambda n: -objects[n][2][1] * objects[n][3][1]):
        _, _, (w0, w1), (h0, h1) = objects[name]
        for _ in range(tries):
            w, h = int(rng.integers(w0, w1 + 1)), int(rng.integers(h0, h1 + 1))
            x, y = int(rng.integers(8, SIZE - w - 8)), int(rng.integers(8, SIZE - h - 8))
            if all(x + w + 8 <= b[0] or b[2] + 8 <= x or y + h + 8 <= b[1] or b[3] + 8 <= y for b in boxes.values()):
                boxes[name] = (x, y, x + w, y + h)
                break
        else:
            return None
    return boxes


def make_scene(scenario, seed):
    """One frame of a scenario: every stand-in object placed at random. Returns the image, the boxes and the
    pixel mask of each object."""
    rng = np.random.default_rng([seed, sum(map(ord, scenario))])
    objects = OBJECTS[scenario]
    boxes = place(rng, objects)
    img = background(rng, scenario)
    masks = {}
    for name, box in boxes.items():
        m = shape_mask(objects[name][0], box)
        img[m] = np.array(objects[name][1], np.float32) + rng.normal(0, 4, size=(int(m.sum()), 3))
        masks[name] = m
    return np.clip(img, 0, 255).astype(np.uint8), boxes, masks


def case_truth(case, scenario, seed, boxes, masks):
    """The truth of one case on a scene: the fraction of each 32x32 region covered by the case's targets."""
    target = np.zeros((SIZE, SIZE), bool)
    for name in TARGETS[case]:
        target |= masks[name]
    cover = target.reshape(GRID, CELL, GRID, CELL).mean(axis=(1, 3)).reshape(-1)
    attention = cover / cover.sum()
    return {
        "case": case, "scenario": scenario, "seed": seed, "synthetic": True,
        "attention": [round(float(a), 6) for a in attention],
        "boxes": [{"name": n, "box": list(boxes[n])} for n in TARGETS[case]],
        "objects": [{"name": n, "box": list(b)} for n, b in sorted(boxes.items())],
    }


def make_sample(case, scenario, seed):
    img, boxes, masks = make_scene(scenario, seed)
    return img, case_truth(case, scenario, seed, boxes, masks)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="dataset directory to write (created; must be empty or new)")
    ap.add_argument("--per-case", type=int, default=4, help="frames per scenario; each case of the scenario has a sample on each (half train, half test)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cases", help="comma-separated subset of case ids (default: all sixteen)")
    args = ap.parse_args(argv)
    if args.per_case < 2:
        ap.error("--per-case must be >= 2 (one train and one test seed at least)")
    cases = _cases()
    chosen = args.cases.split(",") if args.cases else list(cases)
    for c in chosen:
        if c not in cases:
            ap.error(f"unknown case {c}")
    if os.path.exists(os.path.join(args.out, "index.jsonl")):
        ap.error(f"{args.out} already holds a dataset")
    os.makedirs(os.path.join(args.out, "frames"), exist_ok=True)
    os.makedirs(os.path.join(args.out, "truth"), exist_ok=True)
    # Every case of a scenario gets a sample on each frame of that scenario: the frame alone then says nothing
    # about the type or the target, only the reminder does (and frames are encoded once for all the cases).
    lines = []
    scenarios = sorted({cases[c][1] for c in chosen})
    total = len(scenarios) * args.per_case
    for si, scenario in enumerate(scenarios):
        for k in range(args.per_case):
            seed = args.seed * 100000 + si * 1000 + k
            frame = f"frames/synthetic-{scenario}-{k:04d}.png"
            img, boxes, masks = make_scene(scenario, seed)
            png_io.write_png(os.path.join(args.out, frame), img)
            for case in (c for c in chosen if cases[c][1] == scenario):
                typ = cases[case][0]
                sid = f"synthetic-{case}-{k:04d}"
                truth = case_truth(case, scenario, seed, boxes, masks)
                truth["type"] = typ
                with open(os.path.join(args.out, "truth", sid + ".json"), "w") as f:
                    json.dump(truth, f)
                lines.append({"id": sid, "case": case, "scenario": scenario, "type": typ, "seed": seed,
                              "split": "train" if k < (args.per_case + 1) // 2 else "test",
                              "frame": frame, "truth": f"truth/{sid}.json"})
            print(f"\rsynthetic frames {si * args.per_case + k + 1}/{total}", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    with open(os.path.join(args.out, "index.jsonl"), "w") as f:
        for line in lines:
            f.write(json.dumps(line) + "\n")
    print(f"{args.out}: {len(lines)} synthetic samples ({len(chosen)} cases) on {total} frames")
    return 0


if __name__ == "__main__":
    sys.exit(main())
