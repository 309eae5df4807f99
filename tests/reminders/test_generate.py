#!/usr/bin/python3
"""Unit tests of the reminder generator (tools/reminders): the case table, determinism, validity of every
reminder (2..20 engine tokens, no template syntax left), diversity, the CLI, and grammar error messages."""

import collections
import os
import random
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOL = os.path.join(ROOT, "tools", "reminders")
sys.path.insert(0, TOOL)
import generate as gen  # noqa: E402
import grammar_engine  # noqa: E402

# The fixed table of the sixteen cases (src/sim/cases/cases.h): id -> type (the scenario is K = kitchen, F = factory).
CASE_TABLE = {
    "K-A1": "wrong_action", "K-A2": "wrong_action", "K-P1": "wrong_pose", "K-P2": "wrong_pose",
    "K-R1": "wrong_region", "K-R2": "wrong_region", "K-S1": "wrong_spatial_relation",
    "K-S2": "wrong_spatial_relation", "F-A1": "wrong_action", "F-A2": "wrong_action", "F-P1": "wrong_pose",
    "F-P2": "wrong_pose", "F-R1": "wrong_region", "F-R2": "wrong_region", "F-S1": "wrong_spatial_relation",
    "F-S2": "wrong_spatial_relation",
}
PER_CASE = 300


class CaseTable(unittest.TestCase):
    def test_every_case_of_the_table_with_its_type_and_scenario(self):
        self.assertEqual(sorted(gen.CASE_IDS), sorted(CASE_TABLE))
        for case_id, type_name in CASE_TABLE.items():
            self.assertEqual(gen.case_info(case_id),
                             (type_name, "kitchen" if case_id.startswith("K") else "factory"))

    def test_unknown_case_is_a_clear_error(self):
        with self.assertRaisesRegex(KeyError, "unknown case id 'K-Z9'"):
            gen.generate("K-Z9", random.Random(1), 3)


class Determinism(unittest.TestCase):
    def test_same_seed_same_reminders(self):
        for case_id in gen.CASE_IDS:
            a = gen.generate(case_id, random.Random(7), 40)
            b = gen.generate(case_id, random.Random(7), 40)
            self.assertEqual(a, b)
            self.assertNotEqual(a, gen.generate(case_id, random.Random(8), 40))

    def test_int_and_numpy_seeds(self):
        self.assertEqual(gen.generate("F-S1", 5, 10), gen.generate("F-S1", random.Random(5), 10))
        import numpy as np
        self.assertEqual(gen.generate("F-S1", np.random.default_rng(3), 10),
                         gen.generate("F-S1", np.random.default_rng(3), 10))
        with self.assertRaises(TypeError):
            gen.generate("F-S1", "seed", 3)

    def test_a_case_does_not_depend_on_the_others(self):
        alone = gen.generate_all(15, 4, cases=["K-S2"])
        together = [r for r in gen.generate_all(15, 4) if r[0] == "K-S2"]
        self.assertEqual(alone, together)


class Validity(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.samples = {c: gen.generate(c, gen.case_rng(11, c), PER_CASE) for c in gen.CASE_IDS}

    def test_length_in_tokens_and_no_template_syntax(self):
        for case_id, texts in self.samples.items():
            self.assertEqual(len(texts), PER_CASE)
            for t in texts:
                n = len(gen.tokenize(t))
                self.assertTrue(2 <= n <= 20, f"{case_id}: {n} tokens: {t!r}")
                self.assertFalse(set(t) & set("{}()|;\t\n"), f"{case_id}: template syntax left: {t!r}")
                self.assertEqual(t, t.strip())
                self.assertNotIn("  ", t)
                self.assertNotIn(" ,", t)

    def test_diversity(self):
        all_tokens = collections.Counter()
        for case_id, texts in self.samples.items():
            distinct = len({t.lower() for t in texts}) / len(texts)
            self.assertGreaterEqual(distinct, 0.95, case_id)
            lengths = [len(gen.tokenize(t)) for t in texts]
            self.assertGreaterEqual(sum(n <= 4 for n in lengths) / len(texts), 0.10, f"{case_id}: few short ones")
            self.assertGreaterEqual(sum(n >= 10 for n in lengths) / len(texts), 0.10, f"{case_id}: few long ones")
            self.assertGreaterEqual(sum(t.endswith("?") for t in texts) / len(texts), 0.03, case_id)
            vocab = {tok for t in texts for tok in gen.tokenize(t)}
            self.assertGreaterEqual(len(vocab), 150, f"{case_id}: vocabulary of {len(vocab)} words")
            for t in texts:
                all_tokens.update(gen.tokenize(t))
        # the synonyms of the brief all occur
        for word in ("cup mug glass hand gripper claw fingers bin box basket container gear cog part wheel "
                     "person guy lady man woman customer table counter bottle flask plate dish sink basin "
                     "robot please").split():
            self.assertIn(word, all_tokens)

    def test_typos_and_casual_spelling_occur_but_are_a_minority(self):
        texts = [t for ts in self.samples.values() for t in ts]
        words = collections.Counter(w for t in texts for w in gen.tokenize(t))
        rare = sum(1 for w, c in words.items() if c == 1)  # typos make one-off words
        self.assertGreater(rare, 100)
        self.assertTrue(any("gonna" in t for t in texts) and any("dont" in t.lower() for t in texts))
        lower = sum(t == t.lower() for t in texts) / len(texts)
        self.assertTrue(0.15 < lower < 0.6, lower)

    def test_each_case_speaks_of_its_own_scene(self):
        kitchen = {"cup", "mug", "glass", "plate", "sink", "bottle", "water"}
        factory = {"gear", "cog", "bin", "gears", "conveyor", "belt", "teeth"}
        for case_id, texts in self.samples.items():
            toks = collections.Counter(tok for t in texts for tok in gen.tokenize(t))
            own, other = (kitchen, factory) if case_id.startswith("K") else (factory, kitchen)
            self.assertEqual(sum(toks[w] for w in other), 0, f"{case_id} mentions the other scene")
            # cases about the arm itself (K-P2) name no object; the others name theirs now and then
            if case_id != "K-P2":
                self.assertGreater(sum(toks[w] for w in own), PER_CASE // 15, case_id)


class Cli(unittest.TestCase):
    def run_cli(self, *args):
        return subprocess.run([sys.executable, os.path.join(TOOL, "generate.py"), *args],
                              capture_output=True, text=True, timeout=120)

    def test_case_matches_the_module(self):
        r = self.run_cli("--case", "K-A1", "--n", "20", "--seed", "1")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.splitlines(), gen.generate("K-A1", gen.case_rng(1, "K-A1"), 20))

    def test_all_writes_a_tsv(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "r.tsv")
            r = self.run_cli("--all", "--per-case", "5", "--seed", "2", "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(out, encoding="utf-8") as f:
                lines = f.read().splitlines()
        self.assertEqual(lines[0], "case\treminder")
        rows = [line.split("\t") for line in lines[1:]]
        self.assertEqual(len(rows), 16 * 5)
        self.assertEqual(collections.Counter(c for c, _ in rows), {c: 5 for c in CASE_TABLE})
        self.assertEqual([tuple(r) for r in rows], gen.generate_all(5, 2))

    def test_bad_arguments_fail_clearly(self):
        r = self.run_cli("--case", "X-Y1", "--n", "2")
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown case id 'X-Y1'", r.stderr)
        r = self.run_cli("--case", "K-A1", "--n", "-1")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--n must be >= 0", r.stderr)
        r = self.run_cli("--all", "--grammar", "/nonexistent/grammar.txt")
        self.assertEqual(r.returncode, 2)
        self.assertIn("cannot read grammar", r.stderr)


class GrammarErrors(unittest.TestCase):
    BASE = "[case K-A1 wrong_action kitchen]\n"

    def assertBad(self, text, pattern):
        with self.assertRaisesRegex(grammar_engine.GrammarError, pattern):
            grammar_engine.Grammar(text, "g.txt")

    def test_messages_name_the_problem_and_line(self):
        self.assertBad(self.BASE + "grab the (cup|mug\n", r"g.txt:2: unclosed '\('")
        self.assertBad(self.BASE + "grab the {CUP}\n", r"slot \{CUP\} is not defined for case K-A1")
        self.assertBad("[slot X]\na\n[slot X]\nb\n" + self.BASE + "x\n", "g.txt:3: slot X defined twice")
        self.assertBad(self.BASE + "0: never\n", "g.txt:2: weight must be positive")
        self.assertBad("hello\n", "g.txt:1: text before the first")
        self.assertBad("[slot X]\na ; f=1\nb\n" + self.BASE + "{X.f}\n", "not every line of slot X has field 'f'")
        self.assertBad("[slot X]\n{Y}\n[slot Y]\na {X}\n" + self.BASE + "{X}\n", "slot X refers to itself")

    def test_fields_stay_bound_within_a_sentence(self):
        g = grammar_engine.Grammar("[slot S]\nyou ; be=you're\nthe robot ; be=the robot is\n"
                                   + self.BASE + "{S.be} here, {S.be} again\n", "g.txt")
        seen = {g.expand_raw("K-A1", random.Random(i)) for i in range(50)}
        self.assertEqual(seen, {"you're here, you're again", "the robot is here, the robot is again"})

    def test_frames_apply_only_where_their_slots_exist(self):
        g = grammar_engine.Grammar("[frames]\n{FIX}\nhello there\n[case K-A1 wrong_action kitchen]\n"
                                   "[case K-A2 wrong_action kitchen]\n[slot K-A1.FIX]\nlift it\n", "g.txt")
        self.assertEqual({g.expand_raw("K-A1", random.Random(i)) for i in range(40)}, {"lift it", "hello there"})
        self.assertEqual({g.expand_raw("K-A2", random.Random(i)) for i in range(40)}, {"hello there"})


if __name__ == "__main__":
    unittest.main()
