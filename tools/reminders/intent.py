#!/usr/bin/python3
"""Reminders for the intent cases (K-I1, K-I2, F-I1, F-I2): the person names the candidate they meant, the way
people do: by colour, kind, where it stands in the view, a landmark ("beside the plate"), or a mix, often
after a "no" or a "not that one", in a hurry or with a typo. What the robot is doing is visible; which one
was meant is not, so almost every reminder must name it (docs/reminders.md).

As a module (tools/train/dataset.py):
    from intent import intent_reminders, names_candidate
    intent_reminders(truth, random.Random(1), 3) -> 3 reminder strings for truth["intended"]
    names_candidate(reminder, truth["candidates"][k], truth["candidates"]) -> True when it points at k

As a command (prints reminders for one truth file):
    /usr/bin/python3 tools/reminders/intent.py TRUTH.json [--n 10] [--seed 1]
For a directory of truth files (`h2rat_sim avoid`'s intent episodes: one call for the run), one reminder per
file, drawn from a stream seeded by (seed, file name) so that a file's reminder does not depend on which other
files are there (shards of a run agree); written as "name<TAB>reminder" lines, name the file's without ".json":
    /usr/bin/python3 tools/reminders/intent.py --dir TRUTHS --seed 9 --out reminders.tsv
"""
import argparse
import json
import os
import random
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
try:
    import generate  # noqa: E402  (the shared finishing: casual forms, typos, casing, punctuation)
finally:
    if sys.path and sys.path[0] == _HERE:
        sys.path.pop(0)

# Share of reminders that only say "the other one" and name nothing: people do that, but rarely when several
# things could be meant.
VAGUE_SHARE = 0.04

_VAGUE = ["no, the other one", "not that one", "wrong one", "no no, the other", "hmm, not that"]


def _pick(rng, options):
    return options[int(rng.random() * len(options))]


def _where(position):
    return "in the middle" if position == "middle" else f"on the {position}"


def _object_names(c, candidates, rng):
    """Ways to name an object candidate: by colour, kind, position and combinations."""
    colour, kind, position = c.get("colour"), c["kind"], c.get("position")
    kind_word = {"glass": "glass", "mug": "mug", "cup": "cup", "gear": "gear"}.get(kind, kind)
    names = []
    if colour:
        names += [f"the {colour} {kind_word}", f"the {colour} one", f"{colour} {kind_word}", f"the {colour} {kind_word}"]
        if position:
            names += [f"the {colour} {kind_word} {_where(position)}", f"the {colour} one {_where(position)}"]
    # Kind alone where no other candidate is of that kind ("the mug"); with a position otherwise.
    same_kind = sum(1 for o in candidates if o["kind"] == kind)
    if same_kind == 1:
        names += [f"the {kind_word}", f"that {kind_word}"]
    elif position and colour:
        names += [f"the {kind_word} {_where(position)}, the {colour} one"]
    return names


def _place_names(c):
    """Ways to name a place: its description, and for a coloured tray or bin, its colour."""
    desc, colour, kind = c.get("description"), c.get("colour"), c["kind"]
    names = [desc] if desc else []
    if colour and kind == "bin":
        names += [f"in the {colour} bin", f"into the {colour} one", f"the {colour} bin"]
    if colour and kind == "tray":
        names += [f"on the {colour} tray", "on the tray"]
    return names


_OBJECT_FRAMES = [
    "no, {name}", "not that one, {name}", "wrong one, {name}", "I wanted {name}", "get {name} instead",
    "{name} please", "{name}!", "the other one, {name}", "take {name}", "grab {name} not that",
    "no, I meant {name}", "can you get {name}", "{name}, not the {robot}", "stop, {name}", "{name} instead",
]
_GEAR_FRAMES = [
    "no, {name} first", "pick {name}", "that one can wait, take {name}", "{name} is the one", "not that gear, {name}",
    "go for {name}", "{name} first please",
]
_PLACE_FRAMES = [
    "put it {name}", "no, {name}", "{name} please", "not there, {name}", "I want it {name}", "wrong spot, {name}",
    "set it down {name}", "{name}!", "leave it {name}", "no no, {name}", "can you put it {name}",
]
_BIN_FRAMES = [
    "wrong bin, {name}", "{name}!", "drop it {name}", "no, {name}", "that goes {name}", "not that bin, {name}",
    "put it {name}", "{name} please",
]


def _robot_word(robot):
    if robot.get("colour"):
        return f"{robot['colour']} one"
    return "other one"


def _raw(truth, rng):
    candidates = truth["candidates"]
    c = candidates[truth["intended"]]
    robot = candidates[truth["robot_target"]]
    if rng.random() < VAGUE_SHARE:
        return _pick(rng, _VAGUE)
    if c["kind"] in ("spot", "tray", "bin"):
        name = _pick(rng, _place_names(c))
        if c["kind"] == "bin":
            frame = _pick(rng, _BIN_FRAMES)
            if not name.startswith(("in ", "into ")) and frame.startswith(("drop it", "that goes", "put it")):
                name = "in " + name
        else:
            frame = _pick(rng, _PLACE_FRAMES)
        return frame.format(name=name)
    frames = _OBJECT_FRAMES + (_GEAR_FRAMES if c["kind"] == "gear" else [])
    return _pick(rng, frames).format(name=_pick(rng, _object_names(c, candidates, rng)), robot=_robot_word(robot))


def intent_reminders(truth, rng, n):
    """n reminders naming truth's intended candidate, finished like the grammar's (generate.finish)."""
    if "candidates" not in truth or "intended" not in truth:
        raise ValueError("not an intent case's truth: no 'candidates' / 'intended'")
    rng = generate._as_random(rng)
    grammar = generate.load_grammar()
    out = []
    for _ in range(n):
        text = generate.finish(_raw(truth, rng), grammar, rng)
        out.append(text)
    return out


def _words(text):
    return set(generate.tokenize(text))


def names_candidate(reminder, c, candidates):
    """True when the reminder's words point at candidate c and at no other: its colour, or the words of its
    description that no other candidate's description has, or its kind where that kind is its own."""
    words = _words(reminder)
    def own(x):
        w = set()
        if x.get("colour"):
            w.add(x["colour"])
        if x.get("description"):
            w |= _words(x["description"])
        return w
    others = set()
    for o in candidates:
        if o is not c:
            others |= own(o)
    mine = own(c) - others - {"the", "in", "on", "to", "of", "a"}
    if sum(1 for o in candidates if o["kind"] == c["kind"]) == 1:
        mine.add(c["kind"])
    return bool(words & mine)


def reminders_for_dir(directory, seed):
    """{name: one reminder} for every NAME.json truth file in the directory."""
    out = {}
    for entry in sorted(os.listdir(directory)):
        if not entry.endswith(".json"):
            continue
        name = entry[: -len(".json")]
        with open(os.path.join(directory, entry), encoding="utf-8") as f:
            truth = json.load(f)
        out[name] = intent_reminders(truth, random.Random(f"{seed}|{name}"), 1)[0]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("truth", nargs="?")
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--dir", help="a directory of truth files: one reminder each, to --out")
    ap.add_argument("--out", help="with --dir: the TSV to write (name, reminder)")
    args = ap.parse_args(argv)
    if (args.truth is None) == (args.dir is None) or (args.dir is not None) != (args.out is not None):
        print("intent.py: give TRUTH.json, or --dir DIR with --out TSV", file=sys.stderr)
        return 2
    try:
        if args.dir is not None:
            rows = reminders_for_dir(args.dir, args.seed)
            with open(args.out, "w", encoding="utf-8") as f:
                for name, text in rows.items():
                    f.write(f"{name}\t{text}\n")
            return 0
        with open(args.truth, encoding="utf-8") as f:
            truth = json.load(f)
        for r in intent_reminders(truth, random.Random(args.seed), args.n):
            print(r)
    except (OSError, ValueError, KeyError) as e:
        print(f"intent.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
