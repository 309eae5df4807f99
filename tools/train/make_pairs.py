#!/usr/bin/python3
"""Resolves the reminder-frame pairs of a dataset directory into DIR/pairs.tsv (docs/dataset-format.md).

    /usr/bin/python3 tools/train/make_pairs.py DIR [--per-sample 2] [--per-intent-sample N] [--seed 1] [--force]

The trainer and h2rat_eval call this when pairs.tsv is missing; run it yourself to choose another count or
seed. Exit status 2 with a message on bad data."""
import argparse
import collections
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dataset  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("directory")
    ap.add_argument("--per-sample", type=int, default=dataset.DEFAULT_PER_SAMPLE)
    ap.add_argument("--per-intent-sample", type=int, default=None,
                    help="generator reminders per intent sample (default: --per-sample)")
    ap.add_argument("--seed", type=int, default=dataset.DEFAULT_PAIR_SEED)
    ap.add_argument("--force", action="store_true", help="rewrite pairs.tsv even if it exists")
    args = ap.parse_args(argv)
    try:
        samples = dataset.load_index(args.directory)
        path = os.path.join(args.directory, "pairs.tsv")
        if os.path.exists(path) and not args.force:
            pairs = dataset.read_pairs(path, samples)
            print(f"{path}: {len(pairs)} pairs already resolved (use --force to redo)")
            return 0
        pairs = dataset.resolve_pairs(args.directory, samples, args.per_sample, args.seed, args.per_intent_sample)
        dataset.write_pairs(path, pairs)
    except (dataset.DatasetError, ValueError, OSError) as e:
        print(f"make_pairs: {e}", file=sys.stderr)
        return 2
    sources = collections.Counter(src for _, src, _ in pairs)
    print(f"{path}: {len(pairs)} pairs for {len(samples)} samples ("
          + ", ".join(f"{k} {v}" for k, v in sorted(sources.items())) + ")")
    return 0


if __name__ == "__main__":
    sys.exit(main())
