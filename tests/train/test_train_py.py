#!/usr/bin/python3
"""Unit tests of the training tools (tools/train): dataset layout parsing, the reminder resolution rules,
the metric, the synthetic generator's truth, and the trainer's feature-scale folding. Run by ctest with
Debian's /usr/bin/python3 (numpy, torch)."""
import json
import os
import shutil
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools", "train"))
sys.path.insert(0, os.path.join(ROOT, "tools"))

import dataset  # noqa: E402
import make_synthetic_dataset as synth  # noqa: E402
import metrics  # noqa: E402


def sample_line(sid, split="train", seed=1, case="K-A1", typ="wrong_action", **extra):
    obj = {"id": sid, "case": case, "type": typ, "split": split, "seed": seed, "frame": f"frames/{sid}.png",
           "attention": [1.0] + [0.0] * 195}
    obj.update(extra)
    return json.dumps(obj)


class TempDir(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="h2rat_train_test_")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def write(self, name, text):
        with open(os.path.join(self.dir, name), "w", encoding="utf-8") as f:
            f.write(text)


class IndexTest(TempDir):
    def test_reads_valid_index(self):
        self.write("index.jsonl", sample_line("a") + "\n\n" + sample_line("b", "test", 2) + "\n")
        s = dataset.load_index(self.dir)
        self.assertEqual([x.id for x in s], ["a", "b"])
        self.assertEqual(s[1].split, "test")
        self.assertEqual(s[0].type_index, 0)

    def test_errors_name_the_line(self):
        cases = {
            "duplicate": sample_line("a") + "\n" + sample_line("a", seed=2),
            "seed in both splits": sample_line("a") + "\n" + sample_line("b", "test", 1),
            "bad split": sample_line("a", "val"),
            "bad type": sample_line("a", typ="wrong_colour"),
            "path escape": json.dumps({**json.loads(sample_line("a")), "frame": "../x.png"}),
            "truth and attention": json.dumps({**json.loads(sample_line("a")), "truth": "t.json"}),
            "short attention": json.dumps({**json.loads(sample_line("a")), "attention": [1.0]}),
            "not json": "{nope",
        }
        for what, text in cases.items():
            with self.subTest(what):
                self.write("index.jsonl", text + "\n")
                with self.assertRaises(dataset.DatasetError) as e:
                    dataset.load_index(self.dir)
                self.assertIn("index.jsonl:", str(e.exception))

    def test_missing_index(self):
        with self.assertRaises(dataset.DatasetError):
            dataset.load_index(self.dir)


class PairsTest(TempDir):
    def test_rules_in_order_and_deterministic(self):
        self.write("index.jsonl", "\n".join([
            sample_line("inline", reminders=["grab the cup"]),
            sample_line("by-id", seed=2),
            sample_line("by-case", seed=3, case="MY-CASE"),
            sample_line("generated", seed=4, case="F-A2"),
        ]) + "\n")
        self.write("reminders.tsv", "key\treminder\nby-id\tone\nby-id\ttwo\nby-id\tthree\n"
                   "MY-CASE\tp\nMY-CASE\tq\nMY-CASE\tr\n")
        samples = dataset.load_index(self.dir)
        pairs = dataset.resolve_pairs(self.dir, samples, per_sample=2, seed=5)
        by = {}
        for sid, src, text in pairs:
            by.setdefault(sid, []).append((src, text))
        self.assertEqual(by["inline"], [("index", "grab the cup")])
        self.assertEqual(by["by-id"], [("tsv-id", "one"), ("tsv-id", "two"), ("tsv-id", "three")])
        self.assertEqual(len(by["by-case"]), 2)
        self.assertTrue(all(src == "tsv-case" and t in "pqr" for src, t in by["by-case"]))
        self.assertEqual(len(by["generated"]), 2)
        self.assertTrue(all(src == "generator" for src, _ in by["generated"]))
        self.assertEqual(pairs, dataset.resolve_pairs(self.dir, samples, per_sample=2, seed=5))
        self.assertNotEqual([p for p in pairs if p[1] == "generator"],
                            [p for p in dataset.resolve_pairs(self.dir, samples, 2, seed=6) if p[1] == "generator"])
        # written and read back unchanged
        made = dataset.load_or_make_pairs(self.dir, samples, 2, 5)
        self.assertEqual(made, pairs)

    def test_unknown_case_without_reminders(self):
        self.write("index.jsonl", sample_line("x", case="NOT-A-CASE") + "\n")
        with self.assertRaises(dataset.DatasetError):
            dataset.resolve_pairs(self.dir, dataset.load_index(self.dir))

    def test_stale_pairs_file(self):
        self.write("index.jsonl", sample_line("x", reminders=["hi there"]) + "\n")
        self.write("pairs.tsv", "id\tsource\treminder\ngone\tindex\thello\n")
        with self.assertRaises(dataset.DatasetError):
            dataset.load_or_make_pairs(self.dir)


class MetricTest(unittest.TestCase):
    def test_hand_computed(self):  # the same case as tests/train/test_attention_metric.cpp
        truth = np.zeros((1, 196))
        truth[0, [0, 1]] = 1.0
        truth[0, 2] = 0.5
        truth[0, 3] = 0.49
        att = np.zeros((1, 196))
        att[0, 0], att[0, 5], att[0, 2] = 0.4, 0.2, 0.1
        p, r = metrics.precision_recall(truth, att, 0.5)
        self.assertAlmostEqual(p[0], 0.5)
        self.assertAlmostEqual(r[0], 1 / 3)
        p, r = metrics.precision_recall(truth, att, 0.0)
        self.assertAlmostEqual(p[0], 3 / 196)
        self.assertAlmostEqual(r[0], 1.0)

    def test_overall_is_mean_over_types(self):
        truth = np.zeros((4, 196))
        truth[:, 0] = 1
        att = np.zeros((4, 196))
        att[:3, 0] = 1
        att[3, 100] = 1
        s = metrics.attention_summary(truth, att, [0, 0, 0, 2])
        self.assertAlmostEqual(s["accuracy"], 0.5)
        self.assertAlmostEqual(s["per_type"][0]["accuracy"], 1.0)

    def test_uniform_recall_is_one(self):
        truth = np.random.default_rng(1).random((5, 196))
        s = metrics.attention_summary(truth, np.ones((5, 196)), [0, 1, 2, 3, 3])
        self.assertAlmostEqual(s["recall"], 1.0)


class SyntheticTest(unittest.TestCase):
    def test_truth_is_on_the_case_targets(self):
        img, truth = synth.make_sample("F-S1", "factory", 12)
        self.assertEqual(img.shape, (448, 448, 3))
        a = np.asarray(truth["attention"])
        self.assertAlmostEqual(a.sum(), 1.0, places=4)
        boxes = {b["name"]: b["box"] for b in truth["objects"]}
        self.assertEqual({b["name"] for b in truth["boxes"]}, {"gear_defective", "green_bin"})
        for name in ("gear_defective", "green_bin"):  # the centre region of each target has truth
            x0, y0, x1, y1 = boxes[name]
            cx, cy = (x0 + x1) // 2 // 32, (y0 + y1) // 2 // 32
            self.assertGreater(a[cy * 14 + cx], 0)
        x0, y0, x1, y1 = boxes["red_bin"]  # a non-target: its inside regions have none
        self.assertEqual(a[((y0 + y1) // 2 // 32) * 14 + (x0 + x1) // 2 // 32], 0)
        img2, truth2 = synth.make_sample("F-S1", "factory", 12)
        self.assertTrue(np.array_equal(img, img2))
        self.assertEqual(truth, truth2)
        # Another case on the same scene: the same frame, the truth on that case's targets.
        img3, truth3 = synth.make_sample("F-R1", "factory", 12)
        self.assertTrue(np.array_equal(img, img3))
        self.assertEqual([b["name"] for b in truth3["boxes"]], ["gear_good"])


class FeatureScaleTest(unittest.TestCase):
    def test_folding_the_scale_into_w_i_is_exact(self):
        import torch
        from h2rat_py import model as h2m
        torch.manual_seed(0)
        net = h2m.H2RAT(vocab_size=10, embed_dim=4, hidden_dim=8, attention_dim=6)
        feats = torch.rand(2, 196, 512) * 300
        ids = torch.tensor([[2, 3, 4], [5, 6, 0]])
        lengths = torch.tensor([3, 2])
        scale = 1 / 123.0
        scaled = net(ids, lengths, feats * scale)
        with torch.no_grad():
            net.image_proj.weight.mul_(scale)
        folded = net(ids, lengths, feats)
        self.assertTrue(torch.allclose(scaled["probabilities"], folded["probabilities"], atol=1e-5))
        self.assertTrue(torch.allclose(scaled["attention"][1], folded["attention"][1], atol=1e-6))

    def test_shared_frame_forward_equals_the_module(self):
        import torch
        import train
        from h2rat_py import model as h2m
        torch.manual_seed(1)
        net = h2m.H2RAT(vocab_size=12, embed_dim=4, hidden_dim=8, attention_dim=6)
        frames = torch.rand(2, 196, 512)
        frame_of = torch.tensor([0, 1, 1, 0])
        ids = torch.tensor([[2, 3, 4], [5, 6, 0], [7, 0, 0], [8, 9, 10]])
        lengths = torch.tensor([3, 2, 1, 3])
        for border in (0, 2):
            ref = net(ids, lengths, frames[frame_of], border)
            out = train.forward_shared(torch, net, ids, lengths, frames, frame_of, border)
            self.assertTrue(torch.allclose(ref["probabilities"], out["probabilities"], atol=1e-6))
            for a, b in zip(ref["attention"], out["attention"]):
                self.assertTrue(torch.allclose(a, b, atol=1e-7))

    def test_shared_frame_forward_with_context_and_position(self):
        import torch
        import train
        from h2rat_py import model as h2m
        torch.manual_seed(2)
        net = h2m.H2RAT(vocab_size=12, embed_dim=4, hidden_dim=8, attention_dim=6, context_kernel=3, position=1)
        with torch.no_grad():
            for layer in net.attention:  # zero at initialisation; random here so the terms do something
                layer.position.normal_()
                layer.context.weight.normal_()
        frames = torch.rand(2, 196, 512)
        frame_of = torch.tensor([0, 1, 1])
        ids = torch.tensor([[2, 3, 4], [5, 6, 0], [7, 0, 0]])
        lengths = torch.tensor([3, 2, 1])
        ref = net(ids, lengths, frames[frame_of])
        out = train.forward_shared(torch, net, ids, lengths, frames, frame_of, 0)
        for a, b in zip(ref["attention"], out["attention"]):
            self.assertTrue(torch.allclose(a, b, atol=1e-7))
        plain = h2m.H2RAT(vocab_size=12, embed_dim=4, hidden_dim=8, attention_dim=6, context_kernel=3, position=1)
        self.assertTrue(all(float(l.context.weight.abs().max()) == 0 and float(l.position.abs().max()) == 0
                            for l in plain.attention), "the optional terms must start at zero")


class AugmentAndLossTest(unittest.TestCase):
    def test_shift_moves_features_and_truth_together_and_keeps_the_truth(self):
        import torch
        import train
        g = torch.Generator().manual_seed(0)
        feats = torch.arange(3 * 196, dtype=torch.float32).reshape(3, 196, 1) + 1
        frame_of = torch.tensor([0, 0, 1, 2])
        truth = torch.zeros(4, 196)
        truth[0:2, [0, 15]] = 0.5   # top-left corner: may move only down and right
        truth[2, [100, 101]] = 0.5
        truth[3, 195] = 1.0         # bottom-right corner
        for _ in range(20):
            f, t = train.augment_shift(torch, feats, frame_of, truth, 2, g)
            self.assertTrue(torch.allclose(t.sum(1), torch.ones(4)), "truth moved off the grid")
            self.assertTrue(torch.equal(t[0], t[1]), "pairs of one frame must move together")
            for p, fr in enumerate(frame_of.tolist()):
                # each truth cell now holds the feature value that was under it before the move
                old = set((feats[fr, truth[p] > 0, 0]).tolist())
                self.assertEqual(set(f[fr, t[p] > 0, 0].tolist()), old)

    def test_threshold_loss_prefers_the_map_that_scores(self):
        import torch
        import train
        truth = torch.zeros(1, 196)
        truth[0, [10, 11, 12]] = 1.0 / 3
        good = torch.full((1, 196), 1e-4)
        good[0, [10, 11, 12]] = 0.3
        peaky = torch.full((1, 196), 1e-4)
        peaky[0, 10], peaky[0, 11], peaky[0, 12] = 0.9, 0.05, 0.03  # A(0.5) = one region of three
        good, peaky = good / good.sum(), peaky / peaky.sum()
        self.assertLess(float(train.threshold_loss(torch, good, truth)),
                        float(train.threshold_loss(torch, peaky, truth)))
        p, r = metrics.precision_recall(truth.numpy(), good.numpy())
        self.assertEqual((float(p[0]), float(r[0])), (1.0, 1.0))

    def test_metric_form_charges_a_false_region_what_the_metric_does(self):
        import torch
        import train
        truth = torch.zeros(1, 196)
        truth[0, [10, 11, 12]] = 1.0 / 3
        exact = torch.full((1, 196), 1e-6)
        exact[0, [10, 11, 12]] = 0.3
        extra = exact.clone()
        extra[0, 40] = 0.3  # A(0.5) = H plus one region: precision 3/4, recall 1
        exact, extra = exact / exact.sum(), extra / extra.sum()
        loss_exact = float(train.threshold_loss(torch, exact, truth, form="metric"))
        loss_extra = float(train.threshold_loss(torch, extra, truth, form="metric"))
        p, r = metrics.precision_recall(truth.numpy(), extra.numpy())
        self.assertEqual((float(p[0]), float(r[0])), (0.75, 1.0))
        # the soft loss moves by about the metric's own loss, 1 - (0.75 + 1) / 2 = 0.125 (soft membership of
        # the peak regions is sigmoid(2 ln 2) = 0.8, not 1, hence the tolerance)
        self.assertAlmostEqual(loss_extra - loss_exact, 0.125, delta=0.04)
        # the balanced form barely notices the same false region (it is 1 of 193 outside H)
        balanced_gap = float(train.threshold_loss(torch, extra, truth)) - float(train.threshold_loss(torch, exact, truth))
        self.assertLess(balanced_gap, loss_extra - loss_exact)


def random_net(seed):
    import torch
    from h2rat_py import model as h2m
    torch.manual_seed(seed)
    net = h2m.H2RAT(vocab_size=12, embed_dim=4, hidden_dim=8, attention_dim=6, context_kernel=3, position=1)
    with torch.no_grad():
        for layer in net.attention:  # the optional terms start at zero; random here so the division must reach them
            layer.position.normal_()
            layer.context.weight.normal_()
            layer.score.weight.mul_(8)  # peaky maps, as the metric form of the threshold loss leaves them
    return net


class InitTest(unittest.TestCase):
    def test_fine_tuning_starts_from_the_same_function(self):
        """--init: old words keep their ids and vectors, new ones read as <unk> did, and the network fed F x
        scale (as in training) answers what the file's network answers on raw F."""
        import argparse
        import torch
        import train
        from h2rat_py import model as h2m
        from h2rat_py import text
        old = random_net(5)
        old_vocab = [text.PAD, text.UNK] + [f"w{i}" for i in range(10)]
        vocab = train.extended_vocabulary(old_vocab, [text.PAD, text.UNK, "w3", "blue", "w1", "yellow"])
        self.assertEqual(vocab, old_vocab + ["blue", "yellow"])
        info = {"dims": old.dims | {"context_kernel": 3, "position": 1}, "vocabulary": old_vocab}
        args = argparse.Namespace(embed=0, hidden=0, attention=0, context=0, position=False)
        scale = 1 / 50.0
        net = train.initialised_from(torch, h2m, (old, info), vocab, scale, args)
        self.assertEqual((args.embed, args.hidden, args.context, args.position), (4, 8, 3, True))
        feats = torch.rand(2, 196, 512) * 100
        ids = torch.tensor([[2, 3, 12], [5, 13, 0]])  # 12, 13: the new words
        as_unk = torch.tensor([[2, 3, text.UNK_ID], [5, text.UNK_ID, 0]])
        lengths = torch.tensor([3, 2])
        with torch.no_grad():
            ref = old(as_unk, lengths, feats)
            out = net(ids, lengths, feats * scale)
        self.assertTrue(torch.allclose(ref["probabilities"], out["probabilities"], atol=1e-5))
        self.assertTrue(torch.allclose(ref["attention"][1], out["attention"][1], atol=1e-5))


class CalibrationTest(unittest.TestCase):
    def test_temperature_moves_the_threshold_exactly(self):
        import torch
        import train
        net = random_net(3)
        frames = torch.rand(3, 196, 512)
        ids = torch.tensor([[2, 3, 4], [5, 6, 0], [7, 0, 0]])
        lengths = torch.tensor([3, 2, 1])
        before = net(ids, lengths, frames)["attention"][1].detach().numpy()
        train.divide_attention_scores(torch, net.attention[1], 2.0)
        after = net(ids, lengths, frames)["attention"][1].detach().numpy()
        for tau in (0.3, 0.5, 0.8):  # A_after(tau) = A_before(tau ** 2), region for region
            a = after >= tau * after.max(1, keepdims=True)
            b = before >= (tau ** 2) * before.max(1, keepdims=True)
            self.assertTrue((a == b).all())
        self.assertFalse(np.allclose(before, after))

    def test_calibration_finds_the_temperature_of_the_truth(self):
        import torch
        import train
        net = random_net(4)
        rng = np.random.default_rng(4)
        frames = rng.random((6, 196, 512)).astype(np.float16)
        ids = [list(rng.integers(2, 12, size=rng.integers(2, 6))) for _ in range(24)]
        frame_of = [i % 6 for i in range(24)]
        part = train.Pairs.from_arrays(torch, frames, ids, frame_of, [0] * 24, np.zeros((24, 196)))
        # the truth and the labels are what the network itself says at T = 2: T = 2 scores 1 on both
        target = random_net(4)
        train.divide_attention_scores(torch, target.attention[1], 2.0)
        with torch.no_grad():
            out = train.forward_shared(torch, target, part.ids, part.lengths, part.features.float(), part.frame, 0)
        part.truth = out["attention"][1].float()
        part.types = out["probabilities"].argmax(-1)
        t, table = train.calibrate_temperature(torch, net, part, 0, 1.0)
        self.assertEqual(t, 2.0)
        self.assertEqual(len(table), len(train.CALIBRATION_TEMPERATURES))
        v = train.evaluate(torch, net, part, 0, 1.0)  # the chosen temperature is folded into the network
        self.assertEqual((v["type_accuracy"], v["attention_accuracy"]), (1.0, 1.0))
        self.assertLess(min(a for T, _, a in table if T != 2.0), 1.0)


class ProbeAttributesTest(unittest.TestCase):
    """tools/train/probe_attributes.py: the colour descriptor on a drawn frame, and the probe on separable and
    on label-free data."""

    def test_descriptor_reads_the_colour_of_each_region(self):
        import cv2
        import probe_attributes as probe
        image = np.full((448, 448, 3), 128, np.uint8)        # mid grey everywhere
        image[0:32, 32:64] = (0, 0, 255)                      # region 1: pure red (BGR)
        image[32:64, 0:32] = (0, 255, 255)                    # region 14: yellow
        image[64:80, 64:96] = (255, 255, 255)                 # region 30: half white, half grey
        path = os.path.join(tempfile.mkdtemp(prefix="h2rat_probe_"), "f.png")
        cv2.imwrite(path, image)
        d = probe.colour_descriptor(path)
        shutil.rmtree(os.path.dirname(path))
        self.assertEqual(d.shape, (196, probe.HUE_BINS + 4))
        self.assertAlmostEqual(float(d[1, 0]), 1.0)            # red: hue 0, the first bin
        self.assertAlmostEqual(float(d[1, probe.HUE_BINS + 3]), 1.0)  # and strongly saturated
        self.assertAlmostEqual(float(d[14, 3]), 1.0)           # yellow: OpenCV hue 30, the fourth bin of 10
        self.assertAlmostEqual(float(d[30, probe.HUE_BINS]), 0.5)      # white share
        self.assertAlmostEqual(float(d[30, probe.HUE_BINS + 2]), 0.5)  # grey share
        self.assertAlmostEqual(float(d[0, probe.HUE_BINS + 2]), 1.0)
        np.testing.assert_allclose(d[:, :probe.HUE_BINS + 3].sum(1), 1.0, atol=1e-6)  # shares of every pixel

    def test_ridge_separates_what_is_separable_and_nothing_else(self):
        import probe_attributes as probe
        rng = np.random.default_rng(3)
        labels = ["red", "blue", "green"]
        y = [labels[i % 3] for i in range(300)]
        x = rng.normal(size=(300, 20))
        informative = x.copy()
        for i, t in enumerate(y):
            informative[i, labels.index(t)] += 4.0
        self.assertGreater(probe.ridge_accuracy(informative[:200], y[:200], informative[200:], y[200:]), 0.95)
        self.assertLess(probe.ridge_accuracy(x[:200], y[:200], x[200:], y[200:]), 0.55)


class IntentPairsTest(TempDir):
    """resolve_pairs(per_intent_sample=N): N generator reminders for each intent sample, the others as before."""

    def test_intent_samples_get_their_own_count(self):
        os.makedirs(os.path.join(self.dir, "truth"))
        attention = [0.0] * 196
        attention[90] = 1.0
        candidates = [{"entity": e, "kind": k, "colour": c, "position": p, "description": None, "attention": attention,
                       "target_pixels": 100}
                      for e, k, c, p in (("water_cup", "cup", "yellow", "right"), ("mug", "mug", "red", "middle"),
                                         ("glass", "glass", "blue", "left"))]
        truth = {"case": "K-I1", "type": "wrong_region", "attention": attention, "candidates": candidates,
                 "intended": 1, "robot_target": 0, "boxes": [], "objects": []}
        with open(os.path.join(self.dir, "truth", "K-I1-1-i1.json"), "w") as f:
            json.dump(truth, f)
        self.write("index.jsonl", sample_line("K-A1-1") + "\n" + json.dumps(
            {"id": "K-I1-1-i1", "case": "K-I1", "type": "wrong_region", "split": "train", "seed": 1,
             "frame": "frames/K-I1-1.png", "truth": "truth/K-I1-1-i1.json"}) + "\n")
        samples = dataset.load_index(self.dir)
        base = dataset.resolve_pairs(self.dir, samples, per_sample=2, seed=5)
        more = dataset.resolve_pairs(self.dir, samples, per_sample=2, seed=5, per_intent_sample=6)
        count = lambda pairs, sid: sum(1 for p in pairs if p[0] == sid)
        self.assertEqual((count(base, "K-A1-1"), count(base, "K-I1-1-i1")), (2, 2))
        self.assertEqual((count(more, "K-A1-1"), count(more, "K-I1-1-i1")), (2, 6))
        self.assertEqual([p for p in more if p[0] == "K-A1-1"], [p for p in base if p[0] == "K-A1-1"])
        self.assertTrue(all(src == "intent-generator" for sid, src, _ in more if sid == "K-I1-1-i1"))
        with self.assertRaises(ValueError):
            dataset.resolve_pairs(self.dir, samples, per_sample=2, per_intent_sample=0)


if __name__ == "__main__":
    unittest.main()
