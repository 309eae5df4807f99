#!/usr/bin/python3
"""Scores a model on intent development reminders written apart from the generator: makes a dataset
directory of a dataset's intent samples whose pairs are reminders of tools/reminders/intent-dev.tsv that
name each sample's intended candidate, for `h2rat_eval OUT --ablate`.

    /usr/bin/python3 tools/reminders/intent_dev.py DIR OUT [--dev tools/reminders/intent-dev.tsv]
        [--split test] [--per-sample 2] [--seed 1]
    build/apps/h2rat_eval/h2rat_eval OUT --model models/h2rat-jaco.safetensors --ablate

intent-dev.tsv: `case<TAB>names<TAB>reminder`. `names` says how the reminder picks out a candidate:
  colour           the reminder has {colour}, filled with the candidate's colour (unique within a frame);
  kind:K           the candidate's kind is K and no other candidate is of that kind ("the mug");
  entity:E         the candidate is E (a place: tray, cup_target, bottle_side);
  position:P       the candidate stands at P (left, middle, right as seen) and no other one does.
For every intent sample of DIR's split, the rows of its case that name its intended candidate are drawn
(seeded by the sample id, --per-sample of them). OUT gets those samples' index lines, frames/, truth/ and
features/ as links to DIR's (so DIR's feature cache serves it), and pairs.tsv with source "intent-dev".
Exit status 2 with a message on bad input.
"""
import argparse
import json
import os
import random
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
NAMES = ("colour", "kind", "entity", "position")


class DevError(ValueError):
    pass


def read_dev(path):
    rows = []
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    if not lines or lines[0].rstrip("\r") != "case\tnames\treminder":
        raise DevError(f"{path}:1: the header must be 'case<TAB>names<TAB>reminder'")
    for number, line in enumerate(lines[1:], 2):
        if not line.strip():
            continue
        parts = line.rstrip("\r").split("\t")
        if len(parts) != 3 or not all(p.strip() for p in parts):
            raise DevError(f"{path}:{number}: expected case, names and reminder, all non-empty")
        case, names, reminder = parts
        key, _, value = names.partition(":")
        if key not in NAMES or (key == "colour") != (value == "") or (key == "colour") != ("{colour}" in reminder):
            raise DevError(f"{path}:{number}: names must be 'colour' (with {{colour}} in the reminder), "
                           f"'kind:K', 'entity:E' or 'position:P'; got {names!r}")
        rows.append((case, key, value, reminder))
    return rows


def names_candidate(key, value, c, candidates):
    """Does a row of this kind pick out candidate c among the frame's candidates?"""
    if key == "colour":
        return bool(c.get("colour")) and sum(o.get("colour") == c["colour"] for o in candidates) == 1
    if key == "entity":
        return c["entity"] == value
    field = {"kind": "kind", "position": "position"}[key]
    return c.get(field) == value and sum(o.get(field) == value for o in candidates) == 1


def reminders_for(rows, case, truth, rng, n):
    c = truth["candidates"][truth["intended"]]
    fitting = [(key, r) for (k, key, value, r) in rows
               if k == case and names_candidate(key, value, c, truth["candidates"])]
    chosen = rng.sample(fitting, min(n, len(fitting)))
    return [r.replace("{colour}", c.get("colour") or "") for _, r in chosen]


def link(src, dst, name):
    target = os.path.abspath(os.path.join(src, name))
    if os.path.exists(target):
        os.symlink(target, os.path.join(dst, name))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("directory")
    ap.add_argument("out")
    ap.add_argument("--dev", default=os.path.join(HERE, "intent-dev.tsv"))
    ap.add_argument("--split", choices=("train", "test", "all"), default="test")
    ap.add_argument("--per-sample", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    try:
        if a.per_sample < 1:
            raise DevError("--per-sample must be >= 1")
        if os.path.exists(a.out):
            raise DevError(f"{a.out} exists; give a new directory")
        rows = read_dev(a.dev)
        index_path = os.path.join(a.directory, "index.jsonl")
        if not os.path.isfile(index_path):
            raise DevError(f"{a.directory}: no index.jsonl")
        lines, pairs = [], []
        with open(index_path, encoding="utf-8") as f:
            for line in f:
                if not line.strip():
                    continue
                s = json.loads(line)
                if len(s["case"]) < 3 or s["case"][2] != "I" or (a.split != "all" and s["split"] != a.split):
                    continue
                with open(os.path.join(a.directory, s["truth"]), encoding="utf-8") as t:
                    truth = json.load(t)
                rng = random.Random(f"h2rat-intent-dev:{a.seed}:{s['id']}")
                chosen = reminders_for(rows, s["case"], truth, rng, a.per_sample)
                if chosen:
                    lines.append(line if line.endswith("\n") else line + "\n")
                    pairs += [(s["id"], r) for r in chosen]
        if not pairs:
            raise DevError(f"{a.directory}: no intent sample of split {a.split} that a development reminder names")
        os.makedirs(a.out)
        with open(os.path.join(a.out, "index.jsonl"), "w", encoding="utf-8") as f:
            f.writelines(lines)
        with open(os.path.join(a.out, "pairs.tsv"), "w", encoding="utf-8") as f:
            f.write("id\tsource\treminder\n")
            f.writelines(f"{sid}\tintent-dev\t{r}\n" for sid, r in pairs)
        for name in ("frames", "truth", "features"):
            link(a.directory, a.out, name)
    except (DevError, OSError, KeyError, json.JSONDecodeError) as e:
        print(f"intent_dev: {e}", file=sys.stderr)
        return 2
    print(f"intent_dev: {len(pairs)} pairs on {len(lines)} intent samples -> {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
