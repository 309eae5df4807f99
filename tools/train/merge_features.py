#!/usr/bin/python3
"""Appends the feature caches of shard datasets (tools/train/subset_dataset.py --uncached TAG --shard I/N,
each extracted with h2rat_extract) to the cache of the dataset they were cut from.

    /usr/bin/python3 tools/train/merge_features.py SRC TAG SHARD_DIR...

Each shard's DIR/features/TAG.{f16,frames.tsv,json} must be complete and made with the same trunk, backend
and precision as SRC's; their rows go to the end of SRC/features/TAG.f16 and their lines to TAG.frames.tsv
(the layout of docs/dataset-format.md), frames SRC already holds are skipped, and TAG.json gets the new
count. "complete" is left false: run `h2rat_extract SRC` once afterwards, which checks every frame's SHA-256,
encodes anything still missing and marks the cache complete.
"""
import json
import os
import sys

ROW_BYTES = 196 * 512 * 2
SAME = ("format", "version", "backend", "precision", "trunk_sha256", "dtype", "regions", "channels")


def listed(base):
    with open(base + ".frames.tsv", encoding="utf-8") as f:
        return [l for l in f if l.strip()]


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    src, tag, shards = argv[0], argv[1], argv[2:]
    base = os.path.join(src, "features", tag)
    with open(base + ".json", encoding="utf-8") as f:
        info = json.load(f)
    have = {l.split("\t", 1)[0] for l in listed(base)}
    size = os.path.getsize(base + ".f16")
    if size > len(have) * ROW_BYTES:  # an interrupted extraction's unfinished row, as h2rat_extract drops it
        os.truncate(base + ".f16", len(have) * ROW_BYTES)
    elif size < len(have) * ROW_BYTES:
        return f"merge_features: {base}.f16 does not match its frames.tsv (run h2rat_extract {src} first)"
    added = 0
    for shard in shards:
        sbase = os.path.join(shard, "features", tag)
        with open(sbase + ".json", encoding="utf-8") as f:
            sinfo = json.load(f)
        diff = [k for k in SAME if sinfo.get(k) != info.get(k)]
        if diff or not sinfo.get("complete"):
            return f"merge_features: {sbase} is incomplete or differs in {diff}"
        lines = listed(sbase)
        with open(sbase + ".f16", "rb") as fin, open(base + ".f16", "ab") as fout, \
                open(base + ".frames.tsv", "a", encoding="utf-8") as ftsv:
            for r, line in enumerate(lines):
                frame = line.split("\t", 1)[0]
                if frame in have:
                    continue
                fin.seek(r * ROW_BYTES)
                fout.write(fin.read(ROW_BYTES))
                fout.flush()
                ftsv.write(line)  # after its row, as h2rat_extract does: a row counts once its line is written
                have.add(frame)
                added += 1
    info.update(frames=len(have), complete=False)
    with open(base + ".json", "w", encoding="utf-8") as f:
        json.dump(info, f)
    print(f"merge_features: {added} rows added, {len(have)} frames in {base}.f16; now run h2rat_extract {src}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
