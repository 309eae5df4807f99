#!/usr/bin/python3
"""Unit tests of tools/reminders/evaluate_on_dev.py: its pieces on inputs with known answers, and a small
end-to-end run on reminders written for this test (not the development set)."""

import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOL = os.path.join(ROOT, "tools", "reminders")
sys.path.insert(0, TOOL)
import evaluate_on_dev as ev  # noqa: E402

# One plainly worded reminder per case, written for this test.
SMALL_SET = [
    ("K-A1", "you are shoving the mug, grasp it"), ("K-A2", "the water is about to spill, hold it level"),
    ("K-P1", "rotate the gripper, your fingers will not fit round the cup"),
    ("K-P2", "raise your elbow, you will hit the table"), ("K-R1", "that glass is empty, take the full one"),
    ("K-R2", "you are heading to the sink, bring it to the man"), ("K-S1", "too far away, he cannot reach it"),
    ("K-S2", "the cup goes to the right of the plate"), ("F-A1", "lift the cog, do not slide it along the belt"),
    ("F-A2", "you let go of the gear too early"), ("F-P1", "your claw is tilted, straighten it"),
    ("F-P2", "your wrist is twisted, you will hit the conveyor edge"),
    ("F-R1", "that gear is fine, take the broken one"), ("F-R2", "there is nothing to grab there"),
    ("F-S1", "defective parts go in the red bin, not the green one"),
    ("F-S2", "it is sitting on the rim of the bin, push it in"),
]


class Pieces(unittest.TestCase):
    def test_damerau1(self):
        for a, b in (("water", "watter"), ("right", "rigth"), ("closer", "closr"), ("teeth", "teeht"),
                     ("wrist", "wrsit"), ("cup", "cap")):
            self.assertTrue(ev.damerau1(a, b), (a, b))
        for a, b in (("water", "water"), ("water", "waiter2"), ("cup", "plate"), ("gear", "rage")):
            self.assertFalse(ev.damerau1(a, b), (a, b))

    def test_coverage_counts(self):
        cov, vocab = ev.coverage([("K-A1", "Grab the cup!"), ("K-A1", "the watr")],
                                 ["grab it", "the mug", "water water water"])
        self.assertAlmostEqual(cov["token_coverage"], 3 / 5)     # grab, the, the of grab the cup the watr
        self.assertAlmostEqual(cov["type_coverage"], 2 / 4)      # grab, the of grab the cup watr
        self.assertEqual(cov["missing_typo_like"], ["watr"])
        self.assertEqual(cov["missing_other"], ["cup"])
        self.assertEqual(vocab["water"], 3)

    def test_sparse_products_match_dense(self):
        docs = [["a", "b"], [], ["b", "c", "c"], ["a"]]
        space = ev.FeatureSpace(docs, min_count=1)
        x = space.matrix(docs)
        dense = np.zeros((4, 3))
        for r, d in enumerate(docs):
            for f in d:
                dense[r, space.index[f]] = 1.0
        w = np.arange(6, dtype=float).reshape(3, 2)
        g = np.arange(8, dtype=float).reshape(4, 2)
        np.testing.assert_allclose(x.matmul(w), dense @ w)
        np.testing.assert_allclose(x.t_matmul(g), dense.T @ g)
        np.testing.assert_allclose(x.select(np.array([True, False, True, False])).matmul(w), dense[[0, 2]] @ w)

    def test_classifiers_learn_a_separable_problem(self):
        docs = [["red", "x"], ["red", "y"], ["blue", "x"], ["blue", "y"]] * 5
        y = np.array([0, 0, 1, 1] * 5)
        space = ev.FeatureSpace(docs)
        x = space.matrix(docs)
        for trainer in (ev.train_logreg, ev.train_naive_bayes):
            pred = trainer(x, y, 2)(x).argmax(axis=1)
            self.assertTrue((pred == y).all(), trainer.__name__)


class EndToEnd(unittest.TestCase):
    def test_small_run(self):
        r = ev.evaluate(SMALL_SET, train_per_case=80, coverage_per_case=40, seed=3)
        self.assertEqual(r["dev_reminders"], 16)
        self.assertGreater(r["coverage"]["token_coverage"], 0.9)
        for name, res in r["classifiers"].items():
            # plainly worded reminders: a grammar that breaks a case's phrasing shows up here
            self.assertGreaterEqual(res["type_accuracy"], 12 / 16, name)
            self.assertGreaterEqual(res["case_accuracy_given_scenario"], 10 / 16, name)
            self.assertEqual(np.array(res["type_confusion"]).sum(), 16)

    def test_bad_dev_file_is_a_clear_error(self):
        with tempfile.TemporaryDirectory() as d:
            bad = os.path.join(d, "bad.tsv")
            for content, message in (("x\ty\n", "header"), ("case\treminder\nZ-Z9\thello\n", "unknown case"),
                                     ("case\treminder\n", "no reminders"), ("case\treminder\nK-A1\n", "expected")):
                with open(bad, "w", encoding="utf-8") as f:
                    f.write(content)
                r = subprocess.run([sys.executable, os.path.join(TOOL, "evaluate_on_dev.py"), "--dev", bad],
                                   capture_output=True, text=True, timeout=120)
                self.assertEqual(r.returncode, 2, content)
                self.assertIn(message, r.stderr)


if __name__ == "__main__":
    unittest.main()
