#!/usr/bin/python3
"""Builds the PyTorch reference for the C++ parity tests (tests/core/parity_test.cpp).

A seeded H2RAT (nn.Embedding, nn.LSTM, nn.Linear; tools/h2rat_py/model.py) with small but realistic dims is
written in h2rat's safetensors format, together with seeded VGG-like feature maps and, for a set of reminders
(unknown words, one word, exactly the maximum length, over it, punctuation and case), PyTorch's tokens, R,
both attention maps, probabilities and the correction, with and without the border filter.

The reference values are computed in float64 from the float32 weights actually stored in the file (and the
float16 features actually stored), so they are the exact answer the float32 engine approximates; the tool
also prints how far PyTorch's own float32 forward is from them, the noise floor any float32 implementation has.

Usage (Debian's interpreter, which has torch):
    /usr/bin/python3 tools/reference/make_reference.py [--out tests/core/fixtures]
    /usr/bin/python3 tools/reference/make_reference.py --variant context --out tests/core/fixtures/context

--variant context writes a model with both optional terms of the attention score (a 3 x 3 context window and
the per-region position term, docs/model-format.md), their weights random rather than zero.
"""
from __future__ import annotations

import argparse
import copy
import json
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from h2rat_py import model as h2m  # noqa: E402
from h2rat_py import text  # noqa: E402

SEED = 20261214
EMBED_DIM, HIDDEN_DIM, ATTENTION_DIM = 32, 64, 64
NUM_FRAMES = 3
DEFAULT_BORDER = 1  # written to the model file, so "border = model default" is exercised too
TRUNK_SHA256 = "0" * 63 + "1"  # no real trunk: the reference features are synthetic

WORDS = """your fingers will not close around that cup the gripper is too high low left right of bowl put it on
in plate grab handle wrong move arm hand turn wrist rotate box bottle push pull table shelf next to behind front
place a red blue green object pick up do are you going lid mug spoon drawer""".split()

ENTITIES = ["cup", "bowl", "plate", "table", "gripper"]
CORRECTIONS = ["open_gripper_wider", "lower_the_arm", "rotate_wrist", "move_left", "move_right", "regrasp"]

MAX_LENGTH = " ".join((["grab", "the", "red", "cup", "by", "its", "handle", "not", "the", "rim"] * 4)[:32])
OVER_MAX = " ".join(["move", "the", "arm", "a", "bit", "to", "the", "left", "of", "the", "bowl"] * 4)  # 44 words

# (reminder, frame, border option: -1 = the model's default, labelled frame?)
CASES = [
    ("your fingers won't close around that cup", 0, -1, True),
    ("your fingers won't close around that cup", 0, 0, True),
    ("your fingers won't close around that cup", 0, 2, True),
    ("cup", 1, 0, False),
    ("the zorblax is flimflamming near the cup", 2, -1, False),
    ("xyzzy plugh", 0, 0, True),
    (MAX_LENGTH, 1, 3, False),
    (OVER_MAX, 2, 0, True),
    ("Put it on the PLATE, not in the bowl!!", 1, -1, True),
    ("you're going too high, lower the arm", 2, 6, False),
]


def make_model(variant: str = "paper") -> h2m.H2RAT:
    extra = dict(context_kernel=3, position=1) if variant == "context" else {}
    net = h2m.H2RAT(len(VOCABULARY), EMBED_DIM, HIDDEN_DIM, ATTENTION_DIM, **extra)
    with torch.no_grad():
        for layer in net.attention:  # zero at initialisation in training; random here so they are exercised
            if layer.position is not None:
                layer.position.normal_(0.0, 1.0)
            if layer.context is not None:
                layer.context.weight.normal_(0.0, 0.1)
        # PyTorch's default init gives nearly uniform attention; a trained model's is peaked. Sharpen it so the
        # maps (and the border filter's effect on them) are far from trivial.
        for layer in net.attention:
            layer.score.weight.mul_(6.0)
            layer.image.weight.mul_(2.0)
        net.image_proj.weight.mul_(3.0)
        net.answer.weight.mul_(3.0)
    return net


VOCABULARY = [text.PAD, text.UNK] + WORDS


def features_for(rng: np.random.Generator) -> np.ndarray:
    """VGG16 pool5-like: non-negative (ReLU, max-pool), sparse, with a few bright regions."""
    f = np.maximum(rng.normal(0.0, 1.0, (h2m.REGIONS, h2m.CHANNELS)), 0.0)
    bright = rng.choice(h2m.REGIONS, 6, replace=False)
    f[bright] *= 3.0
    return f.astype(np.float16)


def tokens_of(reminder: str):
    r = text.tokenize_full(reminder, h2m.MAX_TOKENS)
    ids = text.encode(r.tokens, VOCABULARY)
    return r.tokens, ids, r.truncated


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join("tests", "core", "fixtures"))
    ap.add_argument("--variant", choices=("paper", "context"), default="paper")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    torch.manual_seed(SEED)
    rng = np.random.default_rng(SEED)
    net = make_model(args.variant)
    p = rng.dirichlet(np.full(len(CORRECTIONS), 0.5), size=(len(h2m.CLASSES), len(ENTITIES)))
    table = {"entities": ENTITIES, "corrections": CORRECTIONS, "probabilities": p.tolist()}
    model_path = os.path.join(args.out, "reference_model.safetensors")
    h2m.save_model(model_path, net, VOCABULARY, TRUNK_SHA256, border=DEFAULT_BORDER, correction_table=table,
                   metadata={"h2rat_reference.seed": str(SEED), "h2rat_reference.tool": "tools/reference/make_reference.py"})

    # Reference arithmetic on exactly what the files hold: float32 weights and float16 features.
    stored, info = h2m.load_model(model_path)
    net64 = copy.deepcopy(stored).double().eval()
    net32 = stored.float().eval()
    frames = np.stack([features_for(rng) for _ in range(NUM_FRAMES)])
    h2m.write_safetensors(os.path.join(args.out, "reference_features.safetensors"), {"frames": frames}, {}, "F16")
    labels = rng.integers(-1, len(ENTITIES), size=h2m.REGIONS)

    assert tokens_of(MAX_LENGTH)[0].__len__() == h2m.MAX_TOKENS and not tokens_of(MAX_LENGTH)[2]
    assert tokens_of(OVER_MAX)[2]
    cases = []
    worst32 = 0.0
    for reminder, frame, border_option, labelled in CASES:
        tokens, ids, truncated = tokens_of(reminder)
        border = DEFAULT_BORDER if border_option < 0 else border_option
        ids_t = torch.tensor([ids])
        lengths = torch.tensor([len(ids)])
        with torch.no_grad():
            out = net64(ids_t, lengths, torch.from_numpy(frames[frame:frame + 1].astype(np.float64)), border)
            out32 = net32(ids_t, lengths, torch.from_numpy(frames[frame:frame + 1].astype(np.float32)), border)
        values = {
            "R": out["R"][0].numpy(),
            "attention1": out["attention"][0][0].numpy(),
            "attention2": out["attention"][1][0].numpy(),
            "probabilities": out["probabilities"][0].numpy(),
        }
        values32 = {"R": out32["R"][0], "attention1": out32["attention"][0][0],
                    "attention2": out32["attention"][1][0], "probabilities": out32["probabilities"][0]}
        for k, v in values.items():
            rel = np.abs(values32[k].double().numpy() - v) / np.maximum(np.abs(v), 1e-3)
            worst32 = max(worst32, float(rel.max()))
        kind = int(np.argmax(values["probabilities"]))
        region_entity = labels.tolist() if labelled else None
        entity, correction, correction_p = -1, -1, 0.0
        if labelled:
            entity = h2m.attended_entity(values["attention2"], region_entity)
            if entity >= 0:
                row = p[kind, entity]
                correction = int(np.argmax(row))
                correction_p = float(row[correction])
        cases.append({
            "reminder": reminder, "frame": frame, "border_option": border_option, "border": border,
            "tokens": tokens, "ids": ids, "unknown_count": sum(1 for i in ids if i == text.UNK_ID),
            "truncated": truncated, "type": h2m.CLASSES[kind],
            **{k: [float(x) for x in v] for k, v in values.items()},
            "region_entity": region_entity, "attended_entity": entity, "correction": correction,
            "correction_probability": correction_p,
        })
        print(f"{len(tokens):2d} tokens{' (truncated)' if truncated else ''}, border {border}: "
              f"{h2m.CLASSES[kind]:<22} p={values['probabilities'].max():.3f} "
              f"max attention {values['attention2'].max():.3f}  {reminder[:50]!r}")

    reference = {
        "generator": "tools/reference/make_reference.py",
        "seed": SEED,
        "torch": torch.__version__,
        "precision": "float64 forward of the stored float32 weights and float16 features",
        "model": "reference_model.safetensors",
        "features": "reference_features.safetensors",
        "dims": info["dims"],
        "default_border": DEFAULT_BORDER,
        "cases": cases,
    }
    with open(os.path.join(args.out, "reference_outputs.json"), "w") as f:
        json.dump(reference, f, indent=1)
        f.write("\n")
    print(f"PyTorch float32 vs float64: worst relative error {worst32:.2e} (relative to max(|ref|, 1e-3))")
    print(f"wrote {len(cases)} cases to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
