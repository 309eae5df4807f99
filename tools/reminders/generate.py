#!/usr/bin/python3
"""Verbal reminders for the sixteen abnormal executions, from the grammar in grammar.txt.

As a module (dataset and training tools):
    from generate import generate, CASE_IDS
    generate("K-A1", random.Random(1), 20) -> list of 20 reminder strings
rng may be a random.Random, a numpy Generator or an int seed; the same seed gives the same reminders.

As a command:
    /usr/bin/python3 tools/reminders/generate.py --case K-A1 --n 20 --seed 1
    /usr/bin/python3 tools/reminders/generate.py --all --per-case 200 --seed 1 --out reminders.tsv
"""

import argparse
import os
import random
import re
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)  # our sibling module, without leaving the importer's sys.path changed
try:
    import grammar_engine  # noqa: E402
finally:
    if sys.path and sys.path[0] == _HERE:
        sys.path.pop(0)

DEFAULT_GRAMMAR = os.path.join(_HERE, "grammar.txt")
MIN_TOKENS = 2
MAX_TOKENS = 20


# ---- tokenizer: the engine's own (tools/h2rat_py/text.py) when present, so lengths are counted the way the
# model counts them; otherwise a close stand-in (lower-case words, apostrophes kept, punctuation dropped).
def _load_tokenizer():
    sys.path.insert(0, os.path.join(_HERE, ".."))
    try:
        from h2rat_py import text as engine_text  # type: ignore
        if callable(getattr(engine_text, "tokenize", None)):
            return engine_text.tokenize, "tools/h2rat_py/text.py"
    except Exception:  # noqa: BLE001 - the other tool may be half-written; fall back rather than fail
        pass
    finally:
        sys.path.pop(0)
    word = re.compile(r"[a-z0-9]+(?:'[a-z]+)*")
    return (lambda s: word.findall(s.lower())), "fallback regex tokenizer"


tokenize, TOKENIZER_NAME = _load_tokenizer()

_grammar_cache = {}


def load_grammar(path=DEFAULT_GRAMMAR):
    path = os.path.abspath(path)
    if path not in _grammar_cache:
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise grammar_engine.GrammarError(f"cannot read grammar {path}: {e.strerror}") from None
        _grammar_cache[path] = grammar_engine.Grammar(text, os.path.basename(path))
    return _grammar_cache[path]


CASE_IDS = tuple(load_grammar().cases)


def case_info(case_id, grammar=None):
    """(type, scenario) of a case id, e.g. ("wrong_action", "kitchen")."""
    g = grammar or load_grammar()
    if case_id not in g.cases:
        raise KeyError(f"unknown case id '{case_id}' (known: {', '.join(g.cases)})")
    c = g.cases[case_id]
    return c.type, c.scenario


# ---- finishing: what a hurried typist does to a sentence --------------------------------------------------
_KEY_ROWS = ["qwertyuiop", "asdfghjkl", "zxcvbnm"]
_KEY_POS = {ch: (r, c) for r, row in enumerate(_KEY_ROWS) for c, ch in enumerate(row)}


def _neighbours(ch):
    if ch not in _KEY_POS:
        return []
    r, c = _KEY_POS[ch]
    out = []
    for dr, dc in ((0, -1), (0, 1), (-1, 0), (-1, 1), (1, -1), (1, 0)):
        rr, cc = r + dr, c + dc
        if 0 <= rr < 3 and 0 <= cc < len(_KEY_ROWS[rr]):
            out.append(_KEY_ROWS[rr][cc])
    return out


def _typo_word(word, rng):
    """One slip of the fingers inside a word: swap, drop, double, or hit a neighbouring key."""
    i = 1 + int(rng.random() * (len(word) - 2))  # keep the first letter: people rarely miss it
    kind = rng.random()
    # Rough shares of slips in typed reminders: swapped neighbours and dropped letters dominate.
    if kind < 0.38:
        return word[:i] + word[i + 1] + word[i] + word[i + 2:] if i + 1 < len(word) else word[:i]
    if kind < 0.76:
        return word[:i] + word[i + 1:]
    if kind < 0.86:
        return word[:i] + word[i] + word[i:]
    near = _neighbours(word[i].lower())
    if not near:
        return word[:i] + word[i + 1:]
    return word[:i] + near[int(rng.random() * len(near))] + word[i + 1:]


def _apply_casual(text, grammar, rng):
    p = grammar.style.get("casual", 0.0)
    for pattern, replacements, own_p in grammar.casual:
        if pattern.search(text) and rng.random() < (p if own_p is None else own_p):
            rep = replacements[int(rng.random() * len(replacements))]
            text = pattern.sub(rep, text, count=1)
    return text


_TELEGRAPHIC_DROP = {"the", "a", "an", "is", "are", "am"}


def _telegraphic(words, grammar, rng):
    if rng.random() < grammar.style.get("telegraphic", 0.0):
        kept = [w for w in words if w.lower() not in _TELEGRAPHIC_DROP]
        if len(kept) >= 2:
            return kept
    return words


def _drop_word(words, grammar, rng):
    droppable = [i for i, w in enumerate(words) if w.lower().strip(",") in _DROPPABLE]
    if len(words) > 3 and droppable and rng.random() < grammar.style.get("drop_word", 0.0):
        del words[droppable[int(rng.random() * len(droppable))]]
    return words


_DROPPABLE = {"the", "a", "to", "it", "is", "are", "of", "your", "you", "that", "on", "in", "and"}


_TYPABLE = re.compile(r"^([A-Za-z]{3,})([,.!?]*)$")


def _add_typos(words, grammar, rng):
    p = grammar.style.get("typo", 0.0)
    n = 0
    while rng.random() < (p if n == 0 else grammar.style.get("second_typo", 0.0)):
        candidates = [i for i, w in enumerate(words) if _TYPABLE.match(w)]
        if not candidates:
            break
        i = candidates[int(rng.random() * len(candidates))]
        m = _TYPABLE.match(words[i])
        words[i] = _typo_word(m.group(1), rng) + m.group(2)
        n += 1
    return words


def _punctuate_and_case(text, grammar, rng):
    st = grammar.style
    text = text.rstrip(" ,")
    n_words = len(text.split())
    if text.endswith("?"):
        if rng.random() < st.get("drop_question_mark", 0.0):
            text = text[:-1]
    elif not text.endswith(("!", ".")):
        short = n_words <= 3
        x = rng.random()
        bang = st.get("bang_short" if short else "bang", 0.3)
        dots = st.get("dots", 0.05)
        period = st.get("period", 0.35)
        if x < bang:
            text += "!" * (1 + (rng.random() < st.get("double_bang", 0.0)))
        elif x < bang + dots:
            text += "..."
        elif x < bang + dots + period:
            text += "."
    x = rng.random()
    if n_words <= 4 and x < st.get("all_caps_short", 0.0):
        return text.upper()
    if x < st.get("all_caps_short", 0.0) + st.get("lower", 0.3):
        return text.lower()
    return text[:1].upper() + text[1:]


_SPACE_FIXES = [(re.compile(r"\s+"), " "), (re.compile(r"\s+([,.!?])"), r"\1"), (re.compile(r",+"), ","),
                (re.compile(r"([,.!?]),"), r"\1"), (re.compile(r"^[\s,]+"), ""),
                (re.compile(r"\b([Aa]) (?=[aeioAEIO])"), r"\1n "),
                # a slot ending in "instead" inside a frame that adds its own ("... instead of pushing it")
                (re.compile(r"\binstead,? instead\b"), "instead")]


def finish(raw, grammar, rng):
    text = raw
    for pattern, rep in _SPACE_FIXES:
        text = pattern.sub(rep, text)
    text = _apply_casual(text.strip(), grammar, rng)
    words = text.split()
    words = _telegraphic(words, grammar, rng)
    words = _drop_word(words, grammar, rng)
    words = _add_typos(words, grammar, rng)
    text = " ".join(words)
    for pattern, rep in _SPACE_FIXES:
        text = pattern.sub(rep, text)
    return _punctuate_and_case(text.strip(), grammar, rng)


def _as_random(rng):
    if isinstance(rng, random.Random):
        return rng
    if isinstance(rng, int):
        return random.Random(rng)
    if hasattr(rng, "integers"):  # numpy.random.Generator: draw a seed from it, so it advances as usual
        return random.Random(int(rng.integers(0, 2**63 - 1)))
    raise TypeError("rng must be a random.Random, a numpy Generator or an int seed")


def generate_one(case_id, rng, grammar=None):
    g = grammar or load_grammar()
    case_info(case_id, g)
    r = _as_random(rng)
    for _ in range(100):
        text = finish(g.expand_raw(case_id, r), g, r)
        if MIN_TOKENS <= len(tokenize(text)) <= MAX_TOKENS:
            return text
    raise grammar_engine.GrammarError(f"case {case_id}: 100 draws in a row fell outside "
                                      f"{MIN_TOKENS}..{MAX_TOKENS} tokens; the grammar needs fixing")


def generate(case_id, rng, n, grammar=None, distinct=True):
    """n reminders for case_id. With distinct=True a repeat is redrawn (a few times) so a dataset gets as
    many different phrasings as the grammar offers; repeats are kept only once the grammar runs dry."""
    g = grammar or load_grammar()
    case_info(case_id, g)
    if not isinstance(n, int) or n < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    r = _as_random(rng)
    out, seen = [], set()
    for _ in range(n):
        text = generate_one(case_id, r, g)
        tries = 0
        while distinct and text.lower() in seen and tries < 20:
            text = generate_one(case_id, r, g)
            tries += 1
        seen.add(text.lower())
        out.append(text)
    return out


def case_rng(seed, case_id):
    """The generator for one case under a global seed, independent of which other cases are generated
    (string seeds are hashed with SHA-512 by Python, so this is stable across runs and versions)."""
    return random.Random(f"h2rat-reminders:{seed}:{case_id}")


def generate_all(per_case, seed, grammar=None, cases=None):
    g = grammar or load_grammar()
    rows = []
    for case_id in cases or g.cases:
        for text in generate(case_id, case_rng(seed, case_id), per_case, g):
            rows.append((case_id, text))
    return rows


def write_tsv(rows, path):
    with open(path, "w", encoding="utf-8") as f:
        f.write("case\treminder\n")
        for case_id, text in rows:
            f.write(f"{case_id}\t{text}\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    what = ap.add_mutually_exclusive_group(required=True)
    what.add_argument("--case", help="one case id, e.g. K-A1")
    what.add_argument("--all", action="store_true", help="every case of the grammar")
    what.add_argument("--list-cases", action="store_true", help="print case id, type, scenario and exit")
    ap.add_argument("--n", type=int, default=10, help="reminders for --case (default 10)")
    ap.add_argument("--per-case", type=int, default=100, help="reminders per case for --all (default 100)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", help="write a TSV (columns case, reminder) here instead of printing")
    ap.add_argument("--grammar", default=DEFAULT_GRAMMAR, help="grammar file (default: grammar.txt here)")
    a = ap.parse_args(argv)
    try:
        g = load_grammar(a.grammar)
        if a.list_cases:
            for c in g.cases.values():
                print(f"{c.id}\t{c.type}\t{c.scenario}")
            return 0
        if a.case is not None:
            if a.case not in g.cases:
                raise KeyError(f"unknown case id '{a.case}' (known: {', '.join(g.cases)})")
            if a.n < 0:
                raise ValueError("--n must be >= 0")
            rows = [(a.case, t) for t in generate(a.case, case_rng(a.seed, a.case), a.n, g)]
        else:
            if a.per_case < 0:
                raise ValueError("--per-case must be >= 0")
            rows = generate_all(a.per_case, a.seed, g)
        if a.out:
            write_tsv(rows, a.out)
            print(f"wrote {len(rows)} reminders to {a.out}", file=sys.stderr)
        else:
            for case_id, text in rows:
                print(f"{case_id}\t{text}" if a.all else text)
        return 0
    except (grammar_engine.GrammarError, KeyError, ValueError, OSError) as e:
        msg = e.args[0] if isinstance(e, KeyError) and e.args else e
        print(f"generate.py: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
