"""Reading a dataset directory in h2rat's layout (docs/dataset-format.md): index, truth, reminders, features.

    import sys; sys.path.insert(0, "tools/train")
    import dataset
    samples = dataset.load_index("data/sim")            # validated list of Sample
    pairs = dataset.load_or_make_pairs("data/sim")       # [(sample id, source, reminder)]
    cache = dataset.FeatureCache.open("data/sim")        # fp16 rows, cache.row_of[frame path]

Errors in the data raise DatasetError with the file and line, so a user's own dataset fails with a message
that says what to fix. Needs /usr/bin/python3 (numpy).
"""
from __future__ import annotations

import importlib
import json
import os
import random
import re
import sys
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

_HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.path.dirname(_HERE)

TYPES = ("wrong_action", "wrong_pose", "wrong_region", "wrong_spatial_relation")
REGIONS = 196
CHANNELS = 512
ROW_BYTES = REGIONS * CHANNELS * 2
SPLITS = ("train", "test")
DEFAULT_PER_SAMPLE = 2
DEFAULT_PAIR_SEED = 1
_ID = re.compile(r"^[A-Za-z0-9._-]+$")


class DatasetError(ValueError):
    pass


@dataclass
class Sample:
    id: str
    case: str
    type: str
    split: str
    frame: str                      # relative to the dataset directory
    truth: Optional[str] = None     # relative path, or None when attention is inline
    attention: Optional[List[float]] = None
    scenario: str = ""
    seed: Optional[int] = None
    reminders: Optional[List[str]] = None
    boxes: Optional[list] = None
    objects: Optional[list] = None
    line: int = 0

    @property
    def type_index(self) -> int:
        return TYPES.index(self.type)


def _fail(where: str, message: str):
    raise DatasetError(f"{where}: {message}")


def _relative_path(value, where: str, key: str) -> str:
    if not isinstance(value, str) or not value:
        _fail(where, f"'{key}' must be a non-empty path string")
    if os.path.isabs(value) or ".." in value.split("/"):
        _fail(where, f"'{key}' must be a path inside the dataset directory, got '{value}'")
    return value


def _attention(value, where: str) -> List[float]:
    if not isinstance(value, list) or len(value) != REGIONS:
        _fail(where, f"'attention' must be a list of {REGIONS} numbers")
    a = np.asarray(value, dtype=np.float64) if all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                   for x in value) else None
    if a is None or not np.all(np.isfinite(a)) or np.any(a < 0) or not np.any(a > 0):
        _fail(where, "'attention' must be finite, non-negative numbers with at least one above 0")
    return [float(x) for x in value]


def parse_sample(obj, where: str) -> Sample:
    if not isinstance(obj, dict):
        _fail(where, "each line must be a JSON object")
    for key in ("id", "case", "type", "split", "frame"):
        if key not in obj:
            _fail(where, f"missing key '{key}'")
    sid = obj["id"]
    if not isinstance(sid, str) or not _ID.match(sid):
        _fail(where, f"'id' must match [A-Za-z0-9._-]+, got {sid!r}")
    if obj["type"] not in TYPES:
        _fail(where, f"'type' must be one of {', '.join(TYPES)}, got {obj['type']!r}")
    if obj["split"] not in SPLITS:
        _fail(where, f"'split' must be train or test, got {obj['split']!r}")
    if not isinstance(obj["case"], str) or not obj["case"] or "\t" in obj["case"]:
        _fail(where, "'case' must be a non-empty string without tabs")
    s = Sample(id=sid, case=obj["case"], type=obj["type"], split=obj["split"],
               frame=_relative_path(obj["frame"], where, "frame"), line=int(where.rsplit(":", 1)[-1]))
    if ("truth" in obj) == ("attention" in obj):
        _fail(where, "give exactly one of 'truth' (a path) and 'attention' (196 numbers)")
    if "truth" in obj:
        s.truth = _relative_path(obj["truth"], where, "truth")
    else:
        s.attention = _attention(obj["attention"], where)
        s.boxes = obj.get("boxes")
        s.objects = obj.get("objects")
    s.scenario = str(obj.get("scenario", ""))
    if "seed" in obj:
        if not isinstance(obj["seed"], int) or isinstance(obj["seed"], bool):
            _fail(where, "'seed' must be an integer")
        s.seed = obj["seed"]
    if "reminders" in obj:
        r = obj["reminders"]
        if not isinstance(r, list) or not all(isinstance(x, str) and x.strip() for x in r):
            _fail(where, "'reminders' must be a list of non-empty strings")
        if any("\t" in x or "\n" in x for x in r):
            _fail(where, "a reminder may not contain a tab or a newline")
        s.reminders = list(r)
    return s


def load_index(directory: str) -> List[Sample]:
    path = os.path.join(directory, "index.jsonl")
    if not os.path.isfile(path):
        raise DatasetError(f"{directory}: no index.jsonl (is this a dataset directory? see docs/dataset-format.md)")
    samples: List[Sample] = []
    seen: Dict[str, int] = {}
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            if not line.strip():
                continue
            where = f"{path}:{number}"
            try:
                obj = json.loads(line)
            except json.JSONDecodeError as e:
                _fail(where, f"not valid JSON ({e.msg})")
            s = parse_sample(obj, where)
            if s.id in seen:
                _fail(where, f"sample id '{s.id}' already used on line {seen[s.id]}")
            seen[s.id] = number
            samples.append(s)
    if not samples:
        raise DatasetError(f"{path}: no samples")
    seeds: Dict[int, str] = {}
    for s in samples:
        if s.seed is None:
            continue
        key = (s.scenario, s.seed)
        other = seeds.setdefault(key, s.split)
        if other != s.split:
            _fail(f"{path}:{s.line}", f"scene seed {s.seed} ({s.scenario or 'no scenario'}) is in both the train "
                  "and the test split: split by seed, never by frame")
    return samples


def load_truth(directory: str, sample: Sample) -> dict:
    """{'attention': np.float32[196], 'boxes': list, 'objects': list or None} of a sample."""
    if sample.attention is not None:
        return {"attention": np.asarray(sample.attention, np.float32), "boxes": sample.boxes or [],
                "objects": sample.objects}
    path = os.path.join(directory, sample.truth)
    try:
        with open(path, encoding="utf-8") as f:
            obj = json.load(f)
    except OSError as e:
        raise DatasetError(f"{path}: cannot read truth of sample {sample.id}: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise DatasetError(f"{path}: not valid JSON ({e.msg})") from None
    if not isinstance(obj, dict) or "attention" not in obj:
        _fail(path, "truth must be a JSON object with 'attention'")
    for key in ("case", "type"):
        if key in obj and obj[key] != getattr(sample, key):
            _fail(path, f"'{key}' is {obj[key]!r} but the index says {getattr(sample, key)!r}")
    return {"attention": np.asarray(_attention(obj["attention"], path), np.float32),
            "boxes": obj.get("boxes", []), "objects": obj.get("objects")}


# ---- reminders -> pairs ------------------------------------------------------------------------------------

def read_reminders_tsv(path: str) -> Dict[str, List[str]]:
    """key (sample id or case) -> reminders, in file order."""
    out: Dict[str, List[str]] = {}
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    if not lines or lines[0].split("\t")[0].strip() not in ("key", "case", "id"):
        _fail(f"{path}:1", "the header must be 'key<TAB>reminder' (or 'case'/'id' as the first column)")
    for number, line in enumerate(lines[1:], 2):
        line = line.rstrip("\r")
        if not line.strip():
            continue
        parts = line.split("\t")
        if len(parts) != 2 or not parts[0] or not parts[1].strip():
            _fail(f"{path}:{number}", "expected 'key<TAB>reminder' with both non-empty")
        out.setdefault(parts[0], []).append(parts[1])
    return out


def _reminders_module(name):
    """tools/reminders/<name>.py: generate (the sixteen cases' grammar) or intent (the intent cases)."""
    sys.path.insert(0, os.path.join(TOOLS, "reminders"))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.pop(0)


def _generator():
    return _reminders_module("generate")


def _intent_generator():
    return _reminders_module("intent")


def is_intent_case(case_id: str) -> bool:
    """The intent cases ("K-I1", ...): their reminders name the candidate the truth says was meant."""
    return len(case_id) >= 3 and case_id[2] == "I"


def intent_truth(directory: str, sample: Sample) -> dict:
    if sample.truth is None:
        raise DatasetError(f"sample {sample.id}: an intent case needs a truth file with 'candidates'")
    path = os.path.join(directory, sample.truth)
    try:
        with open(path, encoding="utf-8") as f:
            obj = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        raise DatasetError(f"{path}: cannot read truth of sample {sample.id}: {e}") from None
    if "candidates" not in obj or "intended" not in obj:
        raise DatasetError(f"{path}: intent case {sample.case} without 'candidates' and 'intended'")
    return obj


def resolve_pairs(directory: str, samples: Sequence[Sample], per_sample: int = DEFAULT_PER_SAMPLE,
                  seed: int = DEFAULT_PAIR_SEED, per_intent_sample: Optional[int] = None) -> List[Tuple[str, str, str]]:
    """The reminder-frame pairs of docs/dataset-format.md, rule by rule; deterministic for (data, seed).
    per_intent_sample (default per_sample): the generator's reminders for an intent sample, where more
    wordings per candidate are what teaches the words to steer."""
    per_intent_sample = per_sample if per_intent_sample is None else per_intent_sample
    if per_sample < 1 or per_intent_sample < 1:
        raise ValueError("per_sample and per_intent_sample must be >= 1")
    tsv_path = os.path.join(directory, "reminders.tsv")
    table = read_reminders_tsv(tsv_path) if os.path.isfile(tsv_path) else {}
    generator = None
    pairs: List[Tuple[str, str, str]] = []
    for s in samples:
        if s.reminders:
            pairs += [(s.id, "index", r) for r in s.reminders]
        elif s.id in table:
            pairs += [(s.id, "tsv-id", r) for r in table[s.id]]
        elif s.case in table:
            pool = table[s.case]
            rng = random.Random(f"h2rat-pairs:{seed}:{s.id}")
            chosen = rng.sample(range(len(pool)), min(per_sample, len(pool)))
            pairs += [(s.id, "tsv-case", pool[i]) for i in chosen]
        elif is_intent_case(s.case):
            rng = random.Random(f"h2rat-pairs:{seed}:{s.id}")
            truth = intent_truth(directory, s)
            pairs += [(s.id, "intent-generator", r)
                      for r in _intent_generator().intent_reminders(truth, rng, per_intent_sample)]
        else:
            if generator is None:
                generator = _generator()
            if s.case not in generator.CASE_IDS:
                raise DatasetError(f"sample {s.id}: case '{s.case}' has no reminders in the index or "
                                   "reminders.tsv, and the reminder generator knows only the sixteen cases")
            rng = random.Random(f"h2rat-pairs:{seed}:{s.id}")
            pairs += [(s.id, "generator", r) for r in generator.generate(s.case, rng, per_sample)]
    return pairs


def write_pairs(path: str, pairs: Sequence[Tuple[str, str, str]]) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("id\tsource\treminder\n")
        for sid, source, reminder in pairs:
            f.write(f"{sid}\t{source}\t{' '.join(reminder.split())}\n")
    os.replace(tmp, path)


def read_pairs(path: str, samples: Sequence[Sample]) -> List[Tuple[str, str, str]]:
    known = {s.id for s in samples}
    pairs = []
    with open(path, encoding="utf-8") as f:
        header = f.readline().rstrip("\n")
        if header != "id\tsource\treminder":
            _fail(f"{path}:1", "the header must be 'id<TAB>source<TAB>reminder'")
        for number, line in enumerate(f, 2):
            line = line.rstrip("\n")
            if not line:
                continue
            parts = line.split("\t")
            if len(parts) != 3 or not parts[2].strip():
                _fail(f"{path}:{number}", "expected 'id<TAB>source<TAB>reminder'")
            if parts[0] not in known:
                _fail(f"{path}:{number}", f"sample '{parts[0]}' is not in index.jsonl (stale pairs.tsv? delete it)")
            pairs.append((parts[0], parts[1], parts[2]))
    return pairs


def load_or_make_pairs(directory: str, samples: Optional[Sequence[Sample]] = None,
                       per_sample: int = DEFAULT_PER_SAMPLE, seed: int = DEFAULT_PAIR_SEED) -> List[Tuple[str, str, str]]:
    samples = samples if samples is not None else load_index(directory)
    path = os.path.join(directory, "pairs.tsv")
    if os.path.isfile(path):
        return read_pairs(path, samples)
    pairs = resolve_pairs(directory, samples, per_sample, seed)
    write_pairs(path, pairs)
    return read_pairs(path, samples)


# ---- features ----------------------------------------------------------------------------------------------

@dataclass
class FeatureCache:
    tag: str
    meta: dict
    rows: np.ndarray                          # memmap float16 [N, 196, 512]
    row_of: Dict[str, int] = field(default_factory=dict)

    @staticmethod
    def tags(directory: str) -> List[str]:
        d = os.path.join(directory, "features")
        if not os.path.isdir(d):
            return []
        return sorted(n[:-5] for n in os.listdir(d) if n.endswith(".json"))

    @classmethod
    def open(cls, directory: str, tag: Optional[str] = None) -> "FeatureCache":
        tags = cls.tags(directory)
        if tag is None:
            if not tags:
                raise DatasetError(f"{directory}/features: no feature cache; run h2rat_extract {directory} first")
            if len(tags) > 1:
                raise DatasetError(f"{directory}/features holds several caches ({', '.join(tags)}): "
                                   "pick one with --features")
            tag = tags[0]
        base = os.path.join(directory, "features", tag)
        try:
            with open(base + ".json", encoding="utf-8") as f:
                meta = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            raise DatasetError(f"{base}.json: cannot read the cache description ({e})") from None
        if meta.get("format") != "h2rat-features" or meta.get("version") != 1 or meta.get("dtype") != "F16":
            raise DatasetError(f"{base}.json: not an h2rat-features v1 F16 cache")
        row_of: Dict[str, int] = {}
        with open(base + ".frames.tsv", encoding="utf-8") as f:
            for number, line in enumerate(f):
                parts = line.rstrip("\n").split("\t")
                if len(parts) != 2:
                    raise DatasetError(f"{base}.frames.tsv:{number + 1}: expected 'frame<TAB>sha256'")
                row_of[parts[0]] = number
        n = len(row_of)
        size = os.path.getsize(base + ".f16")
        if size < n * ROW_BYTES:
            raise DatasetError(f"{base}.f16: {size} bytes for {n} rows of {ROW_BYTES}: truncated, rerun h2rat_extract")
        rows = np.memmap(base + ".f16", dtype="<f2", mode="r", shape=(n, REGIONS, CHANNELS)) if n else \
            np.zeros((0, REGIONS, CHANNELS), np.float16)
        return cls(tag=tag, meta=meta, rows=rows, row_of=row_of)

    def rows_for(self, frames: Sequence[str]) -> np.ndarray:
        missing = [fr for fr in frames if fr not in self.row_of]
        if missing:
            raise DatasetError(f"feature cache {self.tag} lacks {len(missing)} frames (first: {missing[0]}): "
                               "run h2rat_extract again to finish it")
        return np.asarray([self.row_of[fr] for fr in frames], dtype=np.int64)
