"""Reminder tokenizer: the Python twin of src/text/tokenizer.cpp.

The rules are specified in docs/tokenizer.md. Both implementations are checked against the same test vectors
(tests/text/tokenizer_cases.tsv), so a model trained with these tokens sees exactly what the engine feeds it.
The code deliberately works on UTF-8 bytes with the same state machine as the C++ code instead of using
Python's str methods (str.lower, str.isalpha...), whose Unicode tables differ from ours and change between
Python versions.

    from h2rat_py import text
    text.tokenize("Grab the cup, don't push it!")   # ['grab', 'the', 'cup', 'do', 'not', 'push', 'it']
"""
from __future__ import annotations

import collections
from typing import Iterable, List, NamedTuple, Sequence, Tuple, Union

MAX_TOKENS = 32       # h2rat::kMaxTokens: longer reminders keep their first 32 tokens and report truncated
MAX_TOKEN_BYTES = 31  # h2rat::kMaxTokenBytes: longer words are cut at a UTF-8 boundary
PAD = "<pad>"
UNK = "<unk>"
PAD_ID = 0
UNK_ID = 1

_SEPARATOR, _LETTER, _DIGIT, _APOSTROPHE = range(4)

# Non-ASCII code points that separate words (inclusive ranges). Everything else above U+007F that is valid
# UTF-8 counts as a letter. Keep in sync with kSeparatorRanges in src/text/tokenizer.cpp.
_SEPARATOR_RANGES = (
    (0x0080, 0x00BF),    # C1 controls, NBSP, Latin-1 punctuation and symbols (« » ¿ ° ...)
    (0x00D7, 0x00D7),    # multiplication sign
    (0x00F7, 0x00F7),    # division sign
    (0x2000, 0x2018),    # General Punctuation: spaces, zero-width, dashes, quotes (U+2019 is an apostrophe)
    (0x201A, 0x206F),    # ... quotes, bullets, ellipsis, line/paragraph separators, bidi marks
    (0x20A0, 0x20CF),    # currency signs
    (0x2190, 0x2BFF),    # arrows, math operators, technical, box drawing, shapes, misc symbols, dingbats
    (0x2E00, 0x2E7F),    # supplemental punctuation
    (0x3000, 0x303F),    # CJK symbols and punctuation (ideographic space, 、 。 「 」)
    (0xFE00, 0xFE0F),    # variation selectors (follow emoji)
    (0xFE10, 0xFE1F),    # vertical forms
    (0xFE30, 0xFE6F),    # CJK compatibility forms, small form variants
    (0xFEFF, 0xFEFF),    # byte order mark / zero-width no-break space
    (0xFF00, 0xFF0F),    # fullwidth ASCII punctuation ...
    (0xFF1A, 0xFF20),
    (0xFF3B, 0xFF40),
    (0xFF5B, 0xFF65),
    (0xFFF0, 0xFFFF),    # specials, including U+FFFD REPLACEMENT CHARACTER
    (0x1F000, 0x1FAFF),  # emoji, pictographs, playing cards, mahjong
    (0xE0000, 0xE007F),  # tag characters
    (0xE0100, 0xE01EF),  # variation selectors supplement
)
_APOSTROPHES = (0x27, 0x2019, 0x02BC)  # ' RIGHT SINGLE QUOTATION MARK, MODIFIER LETTER APOSTROPHE

# Clitics after an apostrophe inside a word ("you're" -> "you" "are"). "'t" and "'s" have their own rules.
_CLITICS = {
    b"re": (b"are",),
    b"m": (b"am",),
    b"ll": (b"will",),
    b"ve": (b"have",),
    b"d": (b"would",),
}
# Words before "'s" that make it "is" ("it's" -> "it is"); after any other word "'s" is a possessive and dropped.
_IS_WORDS = frozenset((b"it", b"that", b"this", b"there", b"here", b"he", b"she", b"what", b"where", b"who",
                       b"how", b"when", b"why"))
# Irregular stems of "n't": "can't" -> "ca" + "n't" -> "can not".
_NOT_STEMS = {b"ca": b"can", b"wo": b"will", b"sha": b"shall", b"ai": b"is"}
# Whole pieces replaced by canonical words: spoken forms and contractions typed without the apostrophe where
# the apostrophe-less spelling is not itself a common word (so not "cant", "wont", "well", "were", "its", "id").
_COLLOQUIAL = {
    b"gonna": (b"going", b"to"),
    b"wanna": (b"want", b"to"),
    b"gotta": (b"got", b"to"),
    b"gimme": (b"give", b"me"),
    b"lemme": (b"let", b"me"),
    b"kinda": (b"kind", b"of"),
    b"sorta": (b"sort", b"of"),
    b"outta": (b"out", b"of"),
    b"dunno": (b"do", b"not", b"know"),
    b"cannot": (b"can", b"not"),
    b"dont": (b"do", b"not"),
    b"doesnt": (b"does", b"not"),
    b"didnt": (b"did", b"not"),
    b"isnt": (b"is", b"not"),
    b"arent": (b"are", b"not"),
    b"wasnt": (b"was", b"not"),
    b"werent": (b"were", b"not"),
    b"havent": (b"have", b"not"),
    b"hasnt": (b"has", b"not"),
    b"hadnt": (b"had", b"not"),
    b"shouldnt": (b"should", b"not"),
    b"couldnt": (b"could", b"not"),
    b"wouldnt": (b"would", b"not"),
    b"mustnt": (b"must", b"not"),
    b"youre": (b"you", b"are"),
    b"theyre": (b"they", b"are"),
    b"thats": (b"that", b"is"),
    b"theres": (b"there", b"is"),
    b"whats": (b"what", b"is"),
    b"im": (b"i", b"am"),
    b"ive": (b"i", b"have"),
    b"youve": (b"you", b"have"),
    b"youll": (b"you", b"will"),
}


class TokenizeResult(NamedTuple):
    tokens: List[str]
    truncated: bool  # the reminder had more than `capacity` tokens


class _Full(Exception):
    pass


def _decode(b: bytes, i: int) -> Tuple[int, int]:
    """(code point, byte length) of the UTF-8 sequence at b[i]; (-1, 1) for an invalid or incomplete one.

    Strict (Unicode Table 3-7): no overlong forms, no surrogates, nothing above U+10FFFF. An invalid sequence
    consumes one byte, so the next byte is examined on its own (it may start a valid character)."""
    c = b[i]
    if c < 0x80:
        return c, 1
    if 0xC2 <= c <= 0xDF:
        need, cp, lo, hi = 1, c & 0x1F, 0x80, 0xBF
    elif 0xE0 <= c <= 0xEF:
        need, cp = 2, c & 0x0F
        lo, hi = (0xA0, 0xBF) if c == 0xE0 else (0x80, 0x9F) if c == 0xED else (0x80, 0xBF)
    elif 0xF0 <= c <= 0xF4:
        need, cp = 3, c & 0x07
        lo, hi = (0x90, 0xBF) if c == 0xF0 else (0x80, 0x8F) if c == 0xF4 else (0x80, 0xBF)
    else:
        return -1, 1
    if i + need >= len(b):  # incomplete at the end of the input
        return -1, 1
    for k in range(1, need + 1):
        t = b[i + k]
        if k == 1:
            if not lo <= t <= hi:
                return -1, 1
        elif not 0x80 <= t <= 0xBF:
            return -1, 1
        cp = (cp << 6) | (t & 0x3F)
    return cp, need + 1


def _classify(cp: int) -> int:
    if cp < 0:
        return _SEPARATOR
    if cp < 0x80:
        if 0x61 <= cp <= 0x7A or 0x41 <= cp <= 0x5A:
            return _LETTER
        if 0x30 <= cp <= 0x39:
            return _DIGIT
        return _APOSTROPHE if cp == 0x27 else _SEPARATOR
    if cp in _APOSTROPHES:
        return _APOSTROPHE
    for lo, hi in _SEPARATOR_RANGES:
        if lo <= cp <= hi:
            return _SEPARATOR
    return _LETTER


def _lower(piece: bytes) -> bytes:
    """ASCII A-Z and Latin-1 À-Þ (except ×) to lower case; every other byte unchanged."""
    out = bytearray(piece)
    for k in range(len(out)):
        c = out[k]
        if 0x41 <= c <= 0x5A:
            out[k] = c + 0x20
        elif c == 0xC3 and k + 1 < len(out) and 0x80 <= out[k + 1] <= 0x9E and out[k + 1] != 0x97:
            out[k + 1] += 0x20
    return bytes(out)


def _sequence_length(lead: int) -> int:
    return 1 if lead < 0x80 else 2 if lead < 0xE0 else 3 if lead < 0xF0 else 4


def _cut(piece: bytes) -> bytes:
    """The longest prefix of at most MAX_TOKEN_BYTES bytes that ends on a character boundary."""
    if len(piece) <= MAX_TOKEN_BYTES:
        return piece
    i = 0
    while i < len(piece):
        n = _sequence_length(piece[i])
        if i + n > MAX_TOKEN_BYTES:
            break
        i += n
    return piece[:i]


def _scan(b: bytes):
    """Yields ("digits", [bytes]) and ("word", [segment bytes...]) in order; segments are lower-cased and were
    separated by apostrophes that stood between two letters."""
    i, n = 0, len(b)
    while i < n:
        cp, length = _decode(b, i)
        kind = _classify(cp)
        if kind == _DIGIT:
            j = i
            while j < n and 0x30 <= b[j] <= 0x39:
                j += 1
            yield "digits", [b[i:j]]
            i = j
        elif kind == _LETTER:
            segments = []
            start, j = i, i + length
            while True:
                while j < n:
                    cp2, len2 = _decode(b, j)
                    if _classify(cp2) != _LETTER:
                        break
                    j += len2
                if j < n:
                    cp2, len2 = _decode(b, j)
                    if _classify(cp2) == _APOSTROPHE and j + len2 < n:
                        cp3, _ = _decode(b, j + len2)
                        if _classify(cp3) == _LETTER:
                            segments.append(_lower(b[start:j]))
                            start = j = j + len2
                            continue
                segments.append(_lower(b[start:j]))
                break
            yield "word", segments
            i = j
        else:
            i += length


def tokenize_full(reminder: Union[str, bytes, bytearray], capacity: int = MAX_TOKENS) -> TokenizeResult:
    """Tokens of a reminder (str, or any bytes: invalid UTF-8 is a separator) and whether it was truncated."""
    if isinstance(reminder, str):
        data = reminder.encode("utf-8", "surrogatepass")  # lone surrogates become invalid UTF-8 (separators)
    else:
        data = bytes(reminder)
    capacity = max(0, int(capacity))
    tokens: List[str] = []

    def emit(word: bytes) -> None:
        if len(tokens) >= capacity:
            raise _Full()
        tokens.append(word.decode("utf-8"))

    def emit_piece(piece: bytes) -> None:
        expansion = _COLLOQUIAL.get(piece)
        if expansion is not None:
            for word in expansion:
                emit(word)
        else:
            emit(_cut(piece))

    try:
        for kind, segments in _scan(data):
            if kind == "digits":
                emit_piece(segments[0])
                continue
            previous_had_not = False
            for index, current in enumerate(segments):
                following = segments[index + 1] if index + 1 < len(segments) else None
                not_follows = following == b"t" and len(current) >= 2 and current.endswith(b"n")
                body = None
                if index == 0:
                    body = current
                elif current == b"t" and previous_had_not:
                    emit(b"not")
                elif current == b"s":
                    previous = segments[index - 1]
                    if previous in _IS_WORDS:
                        emit(b"is")
                    elif previous == b"let":
                        emit(b"us")
                    # otherwise a possessive: dropped
                elif current in _CLITICS:
                    for word in _CLITICS[current]:
                        emit(word)
                else:
                    body = current
                if body is not None:
                    if not_follows:
                        body = body[:-1]
                        body = _NOT_STEMS.get(body, body)
                    emit_piece(body)
                previous_had_not = not_follows
    except _Full:
        return TokenizeResult(tokens, True)
    return TokenizeResult(tokens, False)


def tokenize(reminder: Union[str, bytes, bytearray], capacity: int = MAX_TOKENS) -> List[str]:
    """The tokens only (at most `capacity`, like the engine)."""
    return tokenize_full(reminder, capacity).tokens


def is_normalised_token(word: str) -> bool:
    """True when `word` is one token that tokenizes to itself (what every vocabulary word must be)."""
    return tokenize_full(word, 2).tokens == [word]


def validate_vocabulary(words: Sequence[str]) -> None:
    """Raises ValueError unless words is a valid h2rat vocabulary (the rules of Vocabulary::assign)."""
    if len(words) < 2 or words[0] != PAD or words[1] != UNK:
        raise ValueError("vocabulary must start with <pad>, <unk>")
    seen = set()
    for index, word in enumerate(words):
        if word in seen:
            raise ValueError(f"vocabulary word {index} '{word}' is a duplicate")
        seen.add(word)
        if index < 2:
            continue
        if not word:
            raise ValueError(f"vocabulary word {index} is empty")
        if not is_normalised_token(word):
            raise ValueError(f"vocabulary word {index} '{word}' is not a normalised token")


def build_vocabulary(reminders: Iterable[Union[str, bytes]], min_count: int = 1,
                     capacity: int = MAX_TOKENS) -> List[str]:
    """<pad>, <unk>, then every token seen at least min_count times in the reminders (as the engine tokenizes
    them, first `capacity` tokens), most frequent first, ties in byte order: deterministic for a given input."""
    counts: collections.Counter = collections.Counter()
    for reminder in reminders:
        counts.update(tokenize(reminder, capacity))
    words = [w for w, c in counts.items() if c >= min_count]
    words.sort(key=lambda w: (-counts[w], w.encode("utf-8")))
    vocabulary = [PAD, UNK] + words
    validate_vocabulary(vocabulary)
    return vocabulary


def encode(tokens: Sequence[str], vocabulary: Union[Sequence[str], dict]) -> List[int]:
    """Vocabulary ids of tokens (UNK_ID for unknown words). Pass a dict word->id to avoid rebuilding it."""
    index = vocabulary if isinstance(vocabulary, dict) else {w: i for i, w in enumerate(vocabulary)}
    return [index.get(t, UNK_ID) for t in tokens]


def _main(argv: Sequence[str]) -> int:
    """Prints the tokens of each argument (or of each stdin line), one reminder per line, for checking by eye:
    /usr/bin/python3 tools/h2rat_py/text.py "Whoa, you're gonna spill it!" """
    import sys
    reminders = list(argv) if argv else [line.rstrip("\n") for line in sys.stdin]
    for reminder in reminders:
        result = tokenize_full(reminder)
        print(" ".join(result.tokens) + ("  [truncated]" if result.truncated else ""))
    return 0


if __name__ == "__main__":
    import sys
    sys.exit(_main(sys.argv[1:]))
