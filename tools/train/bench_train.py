#!/usr/bin/python3
"""Benchmark of the trainer's cost at the shipped model's scale, without a dataset: one training epoch (and one
validation pass) over --frames frames x --per-frame reminders, with RANDOM pool5-like features (timing only:
nothing is learned from them) and reminders from tools/reminders/generate.py.

    /usr/bin/python3 tools/train/bench_train.py --frames 3000 --per-frame 2 --epochs 2 --threads 2

Prints seconds per epoch and the estimate for a full training run (--estimate-epochs). The defaults are the
trainer's defaults (hidden 256, attention 128, embed 64, batch 64).
"""
import argparse
import os
import platform
import random
import sys
import time

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numpy as np  # noqa: E402

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
sys.path.insert(0, os.path.dirname(_HERE))
import train  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=3000, help="training frames (the train half of 6,000)")
    ap.add_argument("--per-frame", type=int, default=2, help="reminders per frame")
    ap.add_argument("--epochs", type=int, default=2)
    ap.add_argument("--estimate-epochs", type=int, default=25)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--hidden", type=int, default=256)
    ap.add_argument("--attention", type=int, default=128)
    ap.add_argument("--embed", type=int, default=64)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--kl", type=float, default=1.0)
    args = ap.parse_args(argv)
    import torch
    from h2rat_py import model as h2m
    from h2rat_py import text
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    gen = train.dataset._generator()
    cases = list(gen.CASE_IDS)
    reminders, types, frame_of = [], [], []
    for f in range(args.frames):
        case = cases[f % len(cases)]
        for r in gen.generate(case, random.Random(f"bench:{f}"), args.per_frame):
            reminders.append(r)
            types.append(train.dataset.TYPES.index(gen.case_info(case)[0]))
            frame_of.append(f)
    vocabulary = text.build_vocabulary(reminders, min_count=2)
    index = {w: i for i, w in enumerate(vocabulary)}
    ids = [text.encode(text.tokenize(r), index) or [text.UNK_ID] for r in reminders]
    # ReLU-like features: mostly zeros, a few large values (pool5's shape), fp16 as the cache holds them.
    feats = (np.maximum(rng.normal(0, 1, (args.frames, 196, 512)), 0) ** 2 * 20).astype(np.float16)
    truth = rng.random((len(ids), 196)).astype(np.float32)
    truth /= truth.sum(1, keepdims=True)
    fit = train.Pairs.from_arrays(torch, feats, ids, frame_of, types, truth)
    net = h2m.H2RAT(vocab_size=len(vocabulary), embed_dim=args.embed, hidden_dim=args.hidden,
                    attention_dim=args.attention)
    opt = torch.optim.Adam(net.parameters(), lr=2e-3)
    g = torch.Generator().manual_seed(0)
    args.word_dropout, args.border = 0.05, 0
    scale = 1.0 / fit.rms()
    cpu0, t0 = time.process_time(), time.time()
    for _ in range(args.epochs):
        train.train_epoch(torch, net, opt, fit, scale, args, g, (args.kl, 0.0))
    per_epoch = (time.time() - t0) / args.epochs
    cpu_epoch = (time.process_time() - cpu0) / args.epochs
    t1 = time.time()
    train.evaluate(torch, net, fit, 0, scale, (args.kl, 0.0))
    val_pass = time.time() - t1
    print(f"bench_train: {len(ids)} pairs on {args.frames} frames, {args.threads} threads, torch {torch.__version__}, "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs visible")
    print(f"  {per_epoch:.1f} s per training epoch (CPU {cpu_epoch:.1f} s), {val_pass:.1f} s per evaluation pass "
          f"over the same pairs; {args.estimate_epochs} epochs + validation of 15% ~ "
          f"{args.estimate_epochs * (per_epoch + 0.15 * val_pass) / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
