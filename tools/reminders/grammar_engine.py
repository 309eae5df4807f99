"""A small, seeded template-grammar engine for the verbal reminders.

The phrasing lives in grammar.txt (data); this module only knows how to read it and expand it.

Grammar file format (line based, '#' starts a comment line):

  [style]                   key = value pairs that tune the finishing step (typos, casing, punctuation).
  [casual]                  rewrites people make when typing fast: `don't => dont | do not`; a prefix
                            `0.05: you => u` gives one rewrite its own probability (default: style casual).
  [slot NAME]               a shared slot: one alternative per line.
  [slot K-A1.NAME]          a slot that exists only for case K-A1 (looked up before the shared one).
  [frames]                  sentence shapes used by every case; a frame whose slots a case does not
                            define is simply not used for that case.
  [case K-A1 wrong_action kitchen]
                            extra whole-sentence templates for one case (also declares its type/scenario).

An alternative line is `[W:] text [; field=value ...]`. W is an optional weight (default 1). Text may use
  {NAME}        expand slot NAME (case slot first, then shared slot); the chosen line is remembered,
  {NAME.f}      expand field f of the line last chosen for NAME in this sentence (chosen now if none yet),
                so "{SUBJ.be} pushing {SUBJ.poss} cup" stays grammatical for "you" and "the robot" alike,
  (a|b|c)       pick one alternative uniformly; (a|) makes "a" optional. Groups nest.
Field values are templates too.
"""

import math
import random
import re

_WEIGHT_PREFIX = re.compile(r"^(\d+(?:\.\d+)?)\s*:\s+")
_SLOT_REF = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)(?:\.([A-Za-z_][A-Za-z0-9_]*))?\}")
_CASE_ID = re.compile(r"^[KF]-[APRS][0-9]$")

MAX_DEPTH = 12


class GrammarError(ValueError):
    """The grammar file is malformed; the message says where."""


# ---- template parsing: text -> tree of ("lit", s) / ("ref", name, field) / ("alt", [seq, ...]) ---------
def _parse_template(text, where):
    pos = 0

    def parse_seq(stop_chars):
        nonlocal pos
        seq = []
        buf = []
        while pos < len(text):
            ch = text[pos]
            if ch in stop_chars:
                break
            if ch == "(":
                if buf:
                    seq.append(("lit", "".join(buf)))
                    buf = []
                pos += 1
                alts = [parse_seq("|)")]
                while pos < len(text) and text[pos] == "|":
                    pos += 1
                    alts.append(parse_seq("|)"))
                if pos >= len(text) or text[pos] != ")":
                    raise GrammarError(f"{where}: unclosed '(' in: {text}")
                pos += 1
                seq.append(("alt", alts))
            elif ch == ")" or ch == "|":
                raise GrammarError(f"{where}: stray '{ch}' in: {text}")
            elif ch == "{":
                m = _SLOT_REF.match(text, pos)
                if not m:
                    raise GrammarError(f"{where}: bad slot reference in: {text}")
                if buf:
                    seq.append(("lit", "".join(buf)))
                    buf = []
                seq.append(("ref", m.group(1), m.group(2)))
                pos = m.end()
            elif ch == "}":
                raise GrammarError(f"{where}: stray '}}' in: {text}")
            else:
                buf.append(ch)
                pos += 1
        if buf:
            seq.append(("lit", "".join(buf)))
        return seq

    seq = parse_seq("")
    if pos != len(text):
        raise GrammarError(f"{where}: stray '{text[pos]}' in: {text}")
    return seq


def _refs(tree, out):
    for node in tree:
        if node[0] == "ref":
            out.append((node[1], node[2]))
        elif node[0] == "alt":
            for seq in node[1]:
                _refs(seq, out)
    return out


class Alternative:
    __slots__ = ("weight", "tree", "fields", "source")

    def __init__(self, weight, tree, fields, source):
        self.weight = weight
        self.tree = tree
        self.fields = fields  # name -> tree
        self.source = source


class WeightedList:
    """Alternatives with weights; pick() draws one with rng.random() only (stable across Python versions)."""

    def __init__(self, name):
        self.name = name
        self.items = []
        self._cumulative = None

    def add(self, alt):
        self.items.append(alt)
        self._cumulative = None

    def pick(self, rng):
        if self._cumulative is None:
            total = 0.0
            self._cumulative = []
            for it in self.items:
                total += it.weight
                self._cumulative.append(total)
        x = rng.random() * self._cumulative[-1]
        lo, hi = 0, len(self._cumulative) - 1
        while lo < hi:
            mid = (lo + hi) // 2
            if self._cumulative[mid] > x:
                hi = mid
            else:
                lo = mid + 1
        return self.items[lo]


def _parse_alternative(line, where):
    weight = 1.0
    m = _WEIGHT_PREFIX.match(line)
    if m:
        weight = float(m.group(1))
        line = line[m.end():]
    if weight <= 0 or not math.isfinite(weight):
        raise GrammarError(f"{where}: weight must be positive")
    parts = [p.strip() for p in line.split(";")]
    fields = {}
    for part in parts[1:]:
        if "=" not in part:
            raise GrammarError(f"{where}: field without '=': {part}")
        key, value = part.split("=", 1)
        key = key.strip()
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", key):
            raise GrammarError(f"{where}: bad field name '{key}'")
        fields[key] = _parse_template(value.strip(), where)
    return Alternative(weight, _parse_template(parts[0], where), fields, where)


class Case:
    def __init__(self, case_id, type_name, scenario):
        self.id = case_id
        self.type = type_name
        self.scenario = scenario
        self.templates = WeightedList(case_id)
        self.frames = None  # WeightedList of the shared frames plus own templates, filled by Grammar


class Grammar:
    def __init__(self, text, source="grammar"):
        self.style = {}
        self.casual = []  # (compiled pattern, [replacements], own probability or None)
        self.slots = {}  # "NAME" or "K-A1.NAME" -> WeightedList
        self.frames = WeightedList("frames")
        self.cases = {}  # id -> Case, in file order
        self._parse(text, source)
        self._link()

    # -- reading -----------------------------------------------------------------------------------------
    def _parse(self, text, source):
        section = None
        target = None
        for lineno, raw in enumerate(text.splitlines(), 1):
            where = f"{source}:{lineno}"
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            if line.startswith("[") and line.endswith("]"):
                section, target = self._open_section(line[1:-1].split(), where)
                continue
            if section is None:
                raise GrammarError(f"{where}: text before the first [section]")
            if section == "style":
                if "=" not in line:
                    raise GrammarError(f"{where}: style lines are key = value")
                key, value = (s.strip() for s in line.split("=", 1))
                try:
                    self.style[key] = float(value)
                except ValueError:
                    raise GrammarError(f"{where}: style value must be a number: {value}") from None
            elif section == "casual":
                if "=>" not in line:
                    raise GrammarError(f"{where}: casual lines are `words => alt | alt`")
                prob = None
                m = _WEIGHT_PREFIX.match(line)
                if m:  # "P: words => ..." gives this rewrite its own probability
                    prob = float(m.group(1))
                    line = line[m.end():]
                src, dst = line.split("=>", 1)
                pattern = re.compile(r"(?<![A-Za-z'])" + re.escape(src.strip()) + r"(?![A-Za-z'])",
                                     re.IGNORECASE)
                self.casual.append((pattern, [d.strip() for d in dst.split("|")], prob))
            else:
                target.add(_parse_alternative(line, where))

    def _open_section(self, words, where):
        if words == ["style"]:
            return "style", None
        if words == ["casual"]:
            return "casual", None
        if words == ["frames"]:
            return "frames", self.frames
        if len(words) == 2 and words[0] == "slot":
            name = words[1]
            if name in self.slots:
                raise GrammarError(f"{where}: slot {name} defined twice")
            if "." in name and not _CASE_ID.match(name.split(".", 1)[0]):
                raise GrammarError(f"{where}: case slot prefix must be a case id: {name}")
            self.slots[name] = WeightedList(name)
            return "slot", self.slots[name]
        if len(words) == 4 and words[0] == "case":
            case_id, type_name, scenario = words[1:]
            if not _CASE_ID.match(case_id):
                raise GrammarError(f"{where}: bad case id {case_id}")
            if case_id in self.cases:
                raise GrammarError(f"{where}: case {case_id} declared twice")
            self.cases[case_id] = Case(case_id, type_name, scenario)
            return "case", self.cases[case_id].templates
        raise GrammarError(f"{where}: unknown section [{' '.join(words)}]")

    # -- checking: every reference must resolve, so a typo in the grammar fails at load, not mid-dataset --
    def _resolves(self, name, case_id):
        return f"{case_id}.{name}" in self.slots or name in self.slots

    def _check_closed(self, tree, case_id, where, seen_slots, path=()):
        for name, field in _refs(tree, []):
            key = f"{case_id}.{name}" if f"{case_id}.{name}" in self.slots else name
            if key not in self.slots:
                raise GrammarError(f"{where}: slot {{{name}}} is not defined for case {case_id}")
            if field is not None and not all(field in a.fields for a in self.slots[key].items):
                raise GrammarError(f"{where}: not every line of slot {key} has field '{field}'")
            if key in path:  # sentences are finite: no slot may (indirectly) contain itself
                raise GrammarError(f"{where}: slot {key} refers to itself (via {' -> '.join(path)})")
            if key not in seen_slots:
                for alt in self.slots[key].items:
                    self._check_closed(alt.tree, case_id, alt.source, seen_slots, path + (key,))
                    for ftree in alt.fields.values():
                        self._check_closed(ftree, case_id, alt.source, seen_slots, path + (key,))
                seen_slots.add(key)

    def _link(self):
        if not self.cases:
            raise GrammarError("grammar declares no [case ...] section")
        for name, lst in self.slots.items():
            if not lst.items:
                raise GrammarError(f"slot {name} has no alternatives")
            if "." in name and name.split(".", 1)[0] not in self.cases:
                raise GrammarError(f"slot {name} belongs to an undeclared case")
        for case in self.cases.values():
            usable = WeightedList(case.id)
            for frame in self.frames.items:
                # A frame applies to a case when every slot it names exists for that case.
                if all(self._resolves(n, case.id) for n, _ in _refs(frame.tree, [])):
                    usable.add(frame)
            for tmpl in case.templates.items:
                usable.add(tmpl)
            if not usable.items:
                raise GrammarError(f"case {case.id} has no usable frame or template")
            for alt in usable.items:
                self._check_closed(alt.tree, case.id, alt.source, set())
            case.frames = usable

    # -- expanding ---------------------------------------------------------------------------------------
    def _lookup(self, name, case_id):
        return self.slots.get(f"{case_id}.{name}") or self.slots[name]

    def _expand(self, tree, case_id, rng, bound, depth):
        if depth > MAX_DEPTH:
            raise GrammarError("template recursion too deep (a slot refers to itself?)")
        out = []
        for node in tree:
            kind = node[0]
            if kind == "lit":
                out.append(node[1])
            elif kind == "alt":
                seq = node[1][int(rng.random() * len(node[1]))]
                out.append(self._expand(seq, case_id, rng, bound, depth + 1))
            else:
                _, name, field = node
                if field is None or name not in bound:
                    bound[name] = self._lookup(name, case_id).pick(rng)
                alt = bound[name]
                chosen = alt.tree if field is None else alt.fields[field]
                out.append(self._expand(chosen, case_id, rng, bound, depth + 1))
        return "".join(out)

    def expand_raw(self, case_id, rng):
        """One sentence before the finishing step (typos, casing, punctuation)."""
        frame = self.cases[case_id].frames.pick(rng)
        return self._expand(frame.tree, case_id, rng, {}, 0)
