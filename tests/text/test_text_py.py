#!/usr/bin/python3
"""Python half of the tokenizer parity tests: tools/h2rat_py/text.py against tests/text/tokenizer_cases.tsv
(the same file test_tokenizer.cpp checks), plus properties on random bytes and the vocabulary helpers.
Run by ctest (label parity) with Debian's /usr/bin/python3; needs only the standard library."""
import os
import random
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools"))

from h2rat_py import text  # noqa: E402


def unescape(field: str) -> bytes:
    """The TSV escapes: \\\\, \\t, \\n, \\r, \\xNN; everything else is UTF-8 as written."""
    raw = field.encode("utf-8")
    out = bytearray()
    i = 0
    while i < len(raw):
        c = raw[i]
        if c != 0x5C:
            out.append(c)
            i += 1
            continue
        if i + 1 >= len(raw):
            raise ValueError(f"dangling backslash in {field!r}")
        e = chr(raw[i + 1])
        if e in "\\tnr":
            out.append({"\\": 0x5C, "t": 0x09, "n": 0x0A, "r": 0x0D}[e])
            i += 2
        elif e == "x":
            out.append(int(raw[i + 2:i + 4].decode("ascii"), 16))
            i += 4
        else:
            raise ValueError(f"unknown escape \\{e} in {field!r}")
    return bytes(out)


def load_cases():
    cases = []
    with open(os.path.join(HERE, "tokenizer_cases.tsv"), encoding="utf-8", newline="\n") as f:
        for number, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if not line or line.startswith("#"):
                continue
            fields = line.split("\t")
            if len(fields) != 4:
                raise ValueError(f"tokenizer_cases.tsv:{number}: {len(fields)} fields, expected 4")
            capacity, source, expected, truncated = fields
            tokens = [unescape(t).decode("utf-8") for t in expected.split(" ")] if expected else []
            cases.append((number, int(capacity), unescape(source), tokens, truncated == "1"))
    return cases


def valid_utf8(s: str) -> bool:
    try:
        s.encode("utf-8").decode("utf-8")
        return True
    except UnicodeError:
        return False


class SharedVectors(unittest.TestCase):
    def test_every_case(self):
        cases = load_cases()
        self.assertGreater(len(cases), 190)
        for number, capacity, source, tokens, truncated in cases:
            with self.subTest(line=number):
                got = text.tokenize_full(source, capacity)
                self.assertEqual(got.tokens, tokens, f"line {number}: {source!r}")
                self.assertEqual(got.truncated, truncated, f"line {number}: {source!r}")

    def test_str_and_bytes_agree(self):
        for _, capacity, source, _, _ in load_cases():
            try:
                as_str = source.decode("utf-8")
            except UnicodeDecodeError:
                continue
            self.assertEqual(text.tokenize_full(as_str, capacity), text.tokenize_full(source, capacity))


class RandomBytes(unittest.TestCase):
    def test_properties(self):
        rng = random.Random(20261214)
        alphabet = b"aZ'- .9\x00\xc3\xa9\x89\xe2\x80\x99\xf0\x9f\x98\xac\xed\xa0\xff"
        for _ in range(5000):
            n = rng.randrange(0, 200)
            if rng.random() < 0.5:
                data = bytes(rng.randrange(256) for _ in range(n))
            else:
                data = bytes(rng.choice(alphabet) for _ in range(n))
            capacity = rng.choice((0, 1, 5, text.MAX_TOKENS))
            result = text.tokenize_full(data, capacity)
            self.assertLessEqual(len(result.tokens), capacity)
            uncapped = text.tokenize_full(data, 10**6)
            self.assertEqual(result.tokens, uncapped.tokens[:capacity])
            self.assertEqual(result.truncated, len(uncapped.tokens) > capacity)
            for token in result.tokens:
                self.assertTrue(token)
                self.assertLessEqual(len(token.encode("utf-8")), text.MAX_TOKEN_BYTES)
                self.assertTrue(valid_utf8(token))
                # Every token is a fixed point: what makes it a valid vocabulary word.
                self.assertEqual(text.tokenize(token), [token], repr(data))


# Path of the C++ helper tests/text/tokenize_cli (ctest passes it with --cli); without it the differential test
# is skipped, so the script also runs on its own.
CLI = None


def random_inputs(count, seed):
    """Random byte strings biased towards the interesting parts of the rules (letters, apostrophes, the
    boundaries of UTF-8 and of the separator ranges, clitics)."""
    rng = random.Random(seed)
    pieces = [b"a", b"Z", b"n", b"t", b"s", b"'", b" ", b"-", b"9", b"\x00", b"\xff", b"\x80", b"\xc3",
              b"\xc3\x89", b"\xc3\x97", b"\xc2\xa0", b"\xe2\x80\x99", b"\xe2\x80\x98", b"\xca\xbc",
              b"\xe2\x80", b"\xed\xa0\x80", b"\xed\x9f\xbf", b"\xf0\x9f\x98\xac", b"\xf4\x90\x80\x80",
              b"\xe2\x82\xac", b"\xe3\x80\x80", b"\xef\xbf\xbd", b"\xef\xbc\x81", b"don", b"ca", b"wo",
              b"it", b"let", b"re", b"ll", b"ve", b"gonna", b"dont", b"youre", b"\xe6\x97\xa5"]
    for _ in range(count):
        mode = rng.random()
        n = rng.randrange(0, 120)
        if mode < 0.3:
            yield bytes(rng.randrange(256) for _ in range(n))
        else:
            yield b"".join(rng.choice(pieces) for _ in range(n // 2))


class Differential(unittest.TestCase):
    def test_random_inputs_match_the_cpp_tokenizer(self):
        if CLI is None:
            self.skipTest("no --cli given (ctest passes tests/text/tokenize_cli)")
        inputs = list(random_inputs(20000, seed=424242))
        inputs += [b"w " * 40, b"x" * 100, b"\xc3\x89" * 40]
        feed = b"".join(data.hex().encode() + b"\n" for data in inputs)
        done = subprocess.run([CLI], input=feed, stdout=subprocess.PIPE, check=True, timeout=60)
        lines = done.stdout.decode("ascii").split("\n")
        self.assertEqual(len(lines), len(inputs) + 1)
        for data, line in zip(inputs, lines):
            flag, _, hex_tokens = line.partition("\t")
            cpp = [bytes.fromhex(t).decode("utf-8") for t in hex_tokens.split(" ")] if hex_tokens else []
            py = text.tokenize_full(data)
            self.assertEqual((cpp, flag == "1"), (py.tokens, py.truncated), repr(data))


class VocabularyHelpers(unittest.TestCase):
    def test_build_vocabulary(self):
        vocab = text.build_vocabulary(["Grab the cup!", "the CUP, don't", "grab it"], min_count=2)
        self.assertEqual(vocab, ["<pad>", "<unk>", "cup", "grab", "the"])
        vocab = text.build_vocabulary(["b a a"], min_count=1)
        self.assertEqual(vocab, ["<pad>", "<unk>", "a", "b"])
        self.assertEqual(text.encode(text.tokenize("a c b"), vocab), [2, text.UNK_ID, 3])

    def test_validate_vocabulary(self):
        text.validate_vocabulary(["<pad>", "<unk>", "cup", "café", "90"])
        for bad in (["<unk>", "<pad>"], ["<pad>"], ["<pad>", "<unk>", "cup", "cup"], ["<pad>", "<unk>", ""],
                    ["<pad>", "<unk>", "Cup"], ["<pad>", "<unk>", "don't"], ["<pad>", "<unk>", "two words"],
                    ["<pad>", "<unk>", "gonna"], ["<pad>", "<unk>", "x" * 32]):
            with self.assertRaises(ValueError, msg=repr(bad)):
                text.validate_vocabulary(bad)


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--cli":
        CLI = sys.argv[2]
        del sys.argv[1:3]
    unittest.main()
