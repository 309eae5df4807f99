#!/usr/bin/python3
"""Writes a smaller dataset that shares a bigger one's frames: the first N distinct frames of its index, or
the frames a (possibly unfinished) feature cache already holds, with those rows of the cache.

    /usr/bin/python3 tools/train/subset_dataset.py SRC DST --cached onednn-fp32 [--max-frames N]
    /usr/bin/python3 tools/train/subset_dataset.py SRC DST --max-frames N [--split test] [--per-case K]
    /usr/bin/python3 tools/train/subset_dataset.py SRC DST --uncached onednn-fp32 --shard 0/2

The last form splits the frames a cache still lacks into shards, to extract them in separate single-threaded
processes (`h2rat_extract DST --threads 1` per shard, then tools/train/merge_features.py SRC DST...): on a
shared machine one process per core keeps going when others take CPU, while one process with a thread per core
waits at every layer for its slowest thread.

Why: feature extraction is the slow step (about 0.7 s per frame on a 2-core AVX2 machine), so a pilot training
on the part extracted so far, or an evaluation at another backend on a few hundred test frames, should not wait
for the whole dataset. `h2rat_sim generate` writes its index seed-major (every case at seed S, then S+1, ...),
so any prefix of it is balanced over the cases.

DST gets (docs/dataset-format.md): index.jsonl (the chosen samples' lines, unchanged), frames/ and truth/ as
symbolic links to SRC's, reminders.tsv copied and pairs.tsv cut to the chosen samples when SRC has them, and with --cached the cache's first rows as
DST/features/<tag>.{f16,frames.tsv,json} (json with "frames" = rows and "complete" = true, plus
"subset_of": SRC). Nothing in SRC is modified.
"""
import argparse
import json
import os
import shutil
import sys
from collections import Counter

ROW_BYTES = 196 * 512 * 2


def read_index(path):
    with open(path, encoding="utf-8") as f:
        return [(line, json.loads(line)) for line in f if line.strip()]


def cached_frames(src, tag):
    with open(os.path.join(src, "features", tag + ".frames.tsv"), encoding="utf-8") as f:
        return [line.split("\t", 1)[0] for line in f if line.strip()]


def choose(index, allowed, max_frames, split, per_case, excluded=None, shard=(0, 1)):
    chosen, frames, per = [], [], Counter()
    distinct = {}
    for line, s in index:
        if split and s["split"] != split:
            continue
        if allowed is not None and s["frame"] not in allowed:
            continue
        if excluded is not None and s["frame"] in excluded:
            continue
        if distinct.setdefault(s["frame"], len(distinct)) % shard[1] != shard[0]:
            continue
        if per_case and per[s["case"]] >= per_case and s["frame"] not in frames:
            continue
        if s["frame"] not in frames:
            if max_frames and len(frames) >= max_frames:
                continue
            frames.append(s["frame"])
        per[s["case"]] += 1
        chosen.append(line)
    return chosen, frames


def link(src, dst, name):
    target = os.path.abspath(os.path.join(src, name))
    if os.path.exists(target) and not os.path.exists(os.path.join(dst, name)):
        os.symlink(target, os.path.join(dst, name))


def copy_pairs(src, dst, ids):
    """The chosen samples' lines of SRC/pairs.tsv, so that DST is scored on the same pairs."""
    path = os.path.join(src, "pairs.tsv")
    if not os.path.exists(path):
        return
    with open(path, encoding="utf-8") as fin, open(os.path.join(dst, "pairs.tsv"), "w", encoding="utf-8") as fout:
        for number, line in enumerate(fin):
            if number == 0 or line.split("\t", 1)[0] in ids:
                fout.write(line)


def copy_cache(src, dst, tag, frames):
    rows = cached_frames(src, tag)
    position = {f: r for r, f in enumerate(rows)}
    os.makedirs(os.path.join(dst, "features"), exist_ok=True)
    base_in, base_out = os.path.join(src, "features", tag), os.path.join(dst, "features", tag)
    with open(base_in + ".frames.tsv", encoding="utf-8") as f:
        lines = {l.split("\t", 1)[0]: l for l in f if l.strip()}
    with open(base_in + ".f16", "rb") as fin, open(base_out + ".f16", "wb") as fout, \
            open(base_out + ".frames.tsv", "w", encoding="utf-8") as ftsv:
        for frame in frames:
            fin.seek(position[frame] * ROW_BYTES)
            row = fin.read(ROW_BYTES)
            if len(row) != ROW_BYTES:
                sys.exit(f"subset_dataset: {base_in}.f16 is shorter than its frames.tsv says")
            fout.write(row)
            ftsv.write(lines[frame])
    with open(base_in + ".json", encoding="utf-8") as f:
        info = json.load(f)
    info.update(frames=len(frames), complete=True, subset_of=os.path.abspath(src))
    with open(base_out + ".json", "w", encoding="utf-8") as f:
        json.dump(info, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--cached", help="only frames this feature cache of SRC holds (tag, e.g. onednn-fp32); copies its rows")
    ap.add_argument("--max-frames", type=int, default=0, help="at most N distinct frames (0 = no limit)")
    ap.add_argument("--split", choices=["train", "test"], help="only samples of this split")
    ap.add_argument("--per-case", type=int, default=0, help="at most K samples per case (0 = no limit)")
    ap.add_argument("--uncached", help="only frames this feature cache of SRC lacks (tag)")
    ap.add_argument("--shard", default="0/1", help="I/N: only every N-th distinct frame, starting at the I-th")
    a = ap.parse_args()
    try:
        shard = tuple(int(x) for x in a.shard.split("/"))
        assert len(shard) == 2 and 0 <= shard[0] < shard[1]
    except (ValueError, AssertionError):
        ap.error("--shard must be I/N with 0 <= I < N")
    if os.path.exists(a.dst):
        sys.exit(f"subset_dataset: {a.dst} exists; give a new directory")
    index = read_index(os.path.join(a.src, "index.jsonl"))
    allowed = set(cached_frames(a.src, a.cached)) if a.cached else None
    excluded = set(cached_frames(a.src, a.uncached)) if a.uncached else None
    chosen, frames = choose(index, allowed, a.max_frames, a.split, a.per_case, excluded, shard)
    if not chosen:
        sys.exit("subset_dataset: no sample matches")
    os.makedirs(a.dst)
    with open(os.path.join(a.dst, "index.jsonl"), "w", encoding="utf-8") as f:
        f.writelines(l if l.endswith("\n") else l + "\n" for l in chosen)
    for name in ("frames", "truth"):
        link(a.src, a.dst, name)
    if os.path.exists(os.path.join(a.src, "reminders.tsv")):
        shutil.copy(os.path.join(a.src, "reminders.tsv"), a.dst)
    copy_pairs(a.src, a.dst, {json.loads(l)["id"] for l in chosen})
    if a.cached:
        copy_cache(a.src, a.dst, a.cached, frames)
    splits = Counter(json.loads(l)["split"] for l in chosen)
    print(f"subset_dataset: {len(chosen)} samples on {len(frames)} frames "
          f"({splits.get('train', 0)} train, {splits.get('test', 0)} test) -> {a.dst}")


if __name__ == "__main__":
    main()
