#!/usr/bin/python3
"""Trains the H2R-AT head on a dataset directory's cached features and exports an h2rat model file.

    /usr/bin/python3 tools/train/train.py DIR --out models/NAME.safetensors [--features onednn-bf16]
        [--kl 1.0] [--epochs 40] [--patience 6] [--seed 1] [--threads 2]

DIR is in the layout of docs/dataset-format.md, with features cached by `h2rat_extract DIR`. Only the train
split is read: a part of it (whole scene seeds, --val-fraction) is held out for early stopping; the test split
is never opened. The vocabulary is built from the training reminders (h2rat_py.text, the engine's tokenizer).
Loss: cross-entropy on the type; with --kl W, plus W x KL(truth || layer-2 attention), the truth map
normalised to sum 1. Adam, fixed seeds, the epoch with the lowest validation loss is exported. The file carries the vocabulary, the trunk SHA-256 of the
features and the training details (data, command, recipe, metrics) in its metadata; a JSON report with the
per-epoch history is written beside it (<out>.training.json).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import sys
import time

# Idle OpenMP threads sleep instead of spinning: on a shared or loaded machine spinning threads made training
# up to 10x slower (measured), and on an idle one passive waiting costs next to nothing.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numpy as np  # noqa: E402

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
sys.path.insert(0, os.path.dirname(_HERE))
import dataset  # noqa: E402
import metrics  # noqa: E402


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("directory", help="dataset directory (docs/dataset-format.md)")
    ap.add_argument("--out", required=True, help="model file to write (.safetensors)")
    ap.add_argument("--features", help="feature cache tag in DIR/features (default: the only one there)")
    ap.add_argument("--kl", type=float, default=0.0, help="weight of the KL supervision of the layer-2 attention "
                    "by the truth map (0 = off)")
    ap.add_argument("--threshold-loss", type=float, default=0.0,
                    help="weight of the smooth attention-metric loss on layer 2 (threshold_loss; 0 = off)")
    ap.add_argument("--threshold-form", choices=("balanced", "metric"), default="balanced",
                    help="balanced: logistic loss averaged over H and over the rest separately; metric: the "
                         "paper's (precision + recall) / 2 with soft membership of A(0.5)")
    ap.add_argument("--threshold-sharpness", type=float, default=2.0,
                    help="slope of the soft membership sigmoid(sharpness (ln(p_i / max p) - ln 0.5)) in the "
                         "threshold loss (larger = closer to the hard threshold, weaker gradients away from it)")
    ap.add_argument("--calibrate", action="store_true",
                    help="after training, choose a temperature T of the layer-2 attention (scores / T) on the "
                         "validation seeds by the validation score and fold it into W_P, b_P and C of layer 2 "
                         "(T = 1 unless another is better): the metric form's maps come out peakier than H")
    ap.add_argument("--kl-layer1", type=float, default=0.0, help="same for layer 1 (0 = off)")
    ap.add_argument("--epochs", type=int, default=40, help="maximum epochs")
    ap.add_argument("--patience", type=int, default=6, help="stop after this many epochs without a lower validation loss")
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--weight-decay", type=float, default=0.0)
    ap.add_argument("--embed", type=int, default=64, help="word embedding width")
    ap.add_argument("--hidden", type=int, default=256, help="LSTM hidden width = width of V and u")
    ap.add_argument("--attention", type=int, default=128, help="attention hidden width")
    ap.add_argument("--context", type=int, default=0, choices=(0, 3, 5),
                    help="K x K spatial context term in each layer's attention score (0 = the paper's per-region "
                         "score): a region's score sees its neighbours' h (docs/model-format.md)")
    ap.add_argument("--position", action="store_true",
                    help="a learned per-region position term in each layer's h (docs/model-format.md)")
    ap.add_argument("--min-count", type=int, default=2, help="words seen fewer times in training become <unk>")
    ap.add_argument("--word-dropout", type=float, default=0.05,
                    help="chance that a training token is replaced by <unk> (robustness to unknown words)")
    ap.add_argument("--feature-dropout", type=float, default=0.0,
                    help="dropout on the pool5 features during training (0 = off): the attention overfits the "
                         "training frames long before the type does, and this is the cheapest regulariser")
    ap.add_argument("--plateau-decay", type=float, default=1.0,
                    help="multiply the learning rate by this when the validation loss has not improved for two "
                         "epochs (1 = constant rate): at a fixed 2e-3 the validation loss swings by 0.1 between "
                         "epochs late in training")
    ap.add_argument("--select", choices=("loss", "score", "calibrated"), default="loss",
                    help="early stopping and export on the validation loss, or on the validation score "
                         "(type accuracy + attention accuracy) / 2, or on that score with the attention accuracy "
                         "the best temperature would give (with --calibrate, the score of the exported model)")
    ap.add_argument("--shift", type=int, default=0,
                    help="translation augmentation: move each training frame's features and truth by up to this "
                         "many regions (0 = off); the truth is never moved off the grid")
    ap.add_argument("--border", type=int, default=0, help="border ring stored as the model's default (0 = off)")
    ap.add_argument("--val-fraction", type=float, default=0.15, help="part of the train split held out")
    ap.add_argument("--per-sample", type=int, default=dataset.DEFAULT_PER_SAMPLE,
                    help="reminders per sample when pairs.tsv must be made")
    ap.add_argument("--pair-seed", type=int, default=dataset.DEFAULT_PAIR_SEED)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2, help="torch threads")
    ap.add_argument("--init", help="start from this h2rat model file instead of random weights (fine-tuning): its "
                    "network sizes replace --embed/--hidden/--attention/--context/--position, its vocabulary is kept "
                    "in order and the training reminders' new words are appended (each starts as <unk>'s vector)")
    ap.add_argument("--note", default="", help="free text stored in the metadata (e.g. 'synthetic test data')")
    args = ap.parse_args(argv)
    if args.epochs < 1 or args.patience < 1 or args.batch < 1 or not 0 < args.val_fraction < 1:
        ap.error("epochs, patience and batch must be >= 1 and val-fraction in (0, 1)")
    if not 0 < args.plateau_decay <= 1:
        ap.error("--plateau-decay must be in (0, 1]")
    if not 0 <= args.feature_dropout < 1:
        ap.error("--feature-dropout must be in [0, 1)")
    return args


def split_validation(samples, fraction, seed):
    """Holds out whole scene seeds (or whole samples when there is no seed) of the train split."""
    groups = sorted({(s.scenario, s.seed) if s.seed is not None else ("id", s.id) for s in samples}, key=str)
    rng = random.Random(f"h2rat-val:{seed}")
    rng.shuffle(groups)
    n_val = max(1, int(round(fraction * len(groups))))
    if n_val >= len(groups):
        raise dataset.DatasetError("the train split has too few scene seeds to hold some out for validation")
    val = set(groups[:n_val])
    key = lambda s: (s.scenario, s.seed) if s.seed is not None else ("id", s.id)  # noqa: E731
    return [s for s in samples if key(s) not in val], [s for s in samples if key(s) in val]


def sha256_of(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def extended_vocabulary(old, new):
    """The initial model's vocabulary, in its order (its word ids keep their embedding rows), then the words of
    `new` it lacks, in `new`'s order."""
    known = set(old)
    return list(old) + [w for w in new if w not in known]


def initialised_from(torch, h2m, initial, vocabulary, scale, args):
    """A network with the initial model's weights for the (extended) vocabulary. The file's W_i has the feature
    scale of its own training folded in (the engine feeds raw features); training feeds F x scale, so W_i is
    divided by it here and multiplied again at export. New words start at <unk>'s embedding: before they are
    learnt the model reads them as it read them before."""
    from h2rat_py import text
    old, info = initial
    dims = info["dims"]
    args.embed, args.hidden, args.attention = dims["embed_dim"], dims["hidden_dim"], dims["attention_dim"]
    args.context, args.position = dims.get("context_kernel", 0), bool(dims.get("position", 0))
    net = h2m.H2RAT(vocab_size=len(vocabulary), embed_dim=args.embed, hidden_dim=args.hidden,
                    attention_dim=args.attention, context_kernel=args.context, position=int(args.position))
    state = old.state_dict()
    n = state["embedding.weight"].shape[0]
    embedding = state["embedding.weight"][text.UNK_ID].repeat(len(vocabulary), 1)
    embedding[:n] = state["embedding.weight"]
    state["embedding.weight"] = embedding
    net.load_state_dict(state, strict=True)
    with torch.no_grad():
        net.image_proj.weight.div_(scale)
    return net


def forward_shared(torch, net, ids, lengths, frame_features, frame_of, border):
    """net.forward for pairs that share frames: V and each layer's W_I V are computed once per distinct frame
    (frame_features [F, 196, 512]) and indexed by frame_of [B]; the same function as H2RAT.forward."""
    import torch.nn.functional as F
    from h2rat_py import model as h2m
    u = net.encode_reminder(ids, lengths)
    V = net.encode_frame(frame_features)
    maps = []
    for layer in net.attention:
        h = torch.tanh(layer.image_term(V)[frame_of] + layer.reminder(u)[:, None, :])
        p = h2m.border_filter(F.softmax(layer.scores(h), dim=-1), border)
        u = torch.bmm(p[:, None, :], V[frame_of]).squeeze(1) + u
        maps.append(p)
    logits = net.answer(u)
    return {"attention": maps, "logits": logits, "probabilities": F.softmax(logits, dim=-1)}


class Pairs:
    """Tensors of one part (fit or validation): token ids, lengths, frame rows, types, truth maps."""

    def __init__(self, torch, directory, samples, pairs, vocabulary, cache):
        from h2rat_py import text
        index = {w: i for i, w in enumerate(vocabulary)}
        by_id = {s.id: s for s in samples}
        frames = sorted({s.frame for s in samples})
        frame_pos = {f: i for i, f in enumerate(frames)}
        rows = cache.rows_for(frames)
        order = np.argsort(rows)  # read the memmap in file order
        feats = np.empty((len(frames), dataset.REGIONS, dataset.CHANNELS), np.float16)
        feats[order] = cache.rows[rows[order]]
        self.features = torch.from_numpy(feats)
        truth = {s.id: dataset.load_truth(directory, s)["attention"] for s in samples}
        ids, lengths, frame_of, types, maps, skipped = [], [], [], [], [], 0
        for sid, _, reminder in pairs:
            if sid not in by_id:
                continue
            toks = text.tokenize(reminder)
            if not toks:
                skipped += 1
                continue
            s = by_id[sid]
            ids.append(text.encode(toks, index))
            lengths.append(len(toks))
            frame_of.append(frame_pos[s.frame])
            types.append(s.type_index)
            maps.append(truth[sid] / truth[sid].sum())
        if not ids:
            raise dataset.DatasetError("no usable reminder-frame pairs in this part of the train split")
        T = max(lengths)
        padded = np.zeros((len(ids), T), np.int64)
        for i, seq in enumerate(ids):
            padded[i, :len(seq)] = seq
        self.ids = torch.from_numpy(padded)
        self.lengths = torch.tensor(lengths, dtype=torch.int64)
        self.frame = torch.tensor(frame_of, dtype=torch.int64)
        self.types = torch.tensor(types, dtype=torch.int64)
        self.truth = torch.from_numpy(np.stack(maps).astype(np.float32))
        self.skipped = skipped

    def __len__(self):
        return len(self.types)

    @classmethod
    def from_arrays(cls, torch, features, ids, frame_of, types, truth):
        """A part built from arrays (for benchmarks and tests): features [F, 196, 512] fp16, ids: token id lists."""
        self = cls.__new__(cls)
        self.features = torch.from_numpy(np.asarray(features, np.float16))
        T = max(len(x) for x in ids)
        padded = np.zeros((len(ids), T), np.int64)
        for i, seq in enumerate(ids):
            padded[i, :len(seq)] = seq
        self.ids = torch.from_numpy(padded)
        self.lengths = torch.tensor([len(x) for x in ids], dtype=torch.int64)
        self.frame = torch.tensor(frame_of, dtype=torch.int64)
        self.types = torch.tensor(types, dtype=torch.int64)
        self.truth = torch.from_numpy(np.asarray(truth, np.float32))
        self.skipped = 0
        return self

    def rms(self):
        """Root mean square of the features (the scale they are trained at; folded into W_i at export)."""
        sample = self.features[:: max(1, len(self.features) // 256)].float()
        return float(sample.pow(2).mean().sqrt())

    def batch(self, idx, scale=1.0):
        """Pairs idx -> (ids, lengths, features of their distinct frames, frame index per pair, types, truth)."""
        T = int(self.lengths[idx].max())
        frames, frame_of = torch_unique(self.frame[idx])
        return (self.ids[idx, :T], self.lengths[idx], self.features[frames].float() * scale, frame_of,
                self.types[idx], self.truth[idx])

    def frame_batches(self, torch, batch, generator):
        """An epoch's batches: frames in random order, each batch the pairs of consecutive frames (about
        `batch` pairs), so that every frame's V is computed once per epoch."""
        order = torch.randperm(len(self.features), generator=generator)
        rank = torch.empty_like(order)
        rank[order] = torch.arange(len(order))
        pairs = torch.argsort(rank[self.frame] * (len(self) + 1) + torch.randperm(len(self), generator=generator))
        for start in range(0, len(pairs), batch):
            yield pairs[start:start + batch]


def threshold_loss(torch, p, truth, sharpness=2.0, form="balanced"):
    """The attention metric made smooth: region i is in the robot region A(0.5) when p_i / max p >= 0.5 and in
    the human region H when truth_i / max truth >= 0.5. A logistic loss on z_i = sharpness (ln(p_i / max p) -
    ln 0.5) against [i in H], averaged over H and over the rest separately (|H| is ~3 of 196 regions), then over
    the samples. KL(truth || p) puts the attention mass in the right place; this decides which regions pass the
    threshold, the part of the metric KL leaves loose (the maps come out peakier than H). form="metric" scores
    the same soft membership sigmoid(z_i) with the metric itself instead (soft_metric_loss)."""
    import torch.nn.functional as F
    log_ratio = torch.log(p.clamp_min(1e-30))
    log_ratio = log_ratio - log_ratio.max(dim=1, keepdim=True).values
    z = sharpness * (log_ratio - float(np.log(0.5)))
    human = metrics.human_region(truth).to(p.dtype)
    if form == "metric":
        return soft_metric_loss(torch.sigmoid(z), human)
    inside = (F.softplus(-z) * human).sum(1) / human.sum(1).clamp_min(1)
    outside = (F.softplus(z) * (1 - human)).sum(1) / (1 - human).sum(1).clamp_min(1)
    return (inside + outside).mean()


def soft_metric_loss(robot, human):
    """1 - (precision + recall) / 2 with soft membership robot_i in [0, 1] of A(0.5): precision =
    sum(robot * human) / sum(robot), recall = sum(robot * human) / sum(human), per sample, then averaged. Unlike
    the balanced form, one false region costs what it costs the metric (~1/|A| of precision), not 1/193 of an
    average over the regions outside H."""
    hit = (robot * human).sum(1)
    precision = hit / robot.sum(1).clamp_min(1e-6)
    recall = hit / human.sum(1).clamp_min(1)
    return 1.0 - 0.5 * (precision + recall).mean()


def losses(torch, out, types, truth, kl_weights, threshold_weight=0.0, threshold_form="balanced",
           threshold_sharpness=2.0):
    """Cross-entropy on the type, the weighted KL(truth || attention) terms (kl_weights = (layer 2, layer 1)) and,
    with threshold_weight > 0, the layer-2 threshold loss; returns (cross-entropy, attention terms)."""
    import torch.nn.functional as F
    ce = F.cross_entropy(out["logits"], types)
    kl = torch.zeros(())
    for weight, layer in zip(kl_weights, (1, 0)):
        if weight > 0:
            log_p = torch.log(out["attention"][layer].clamp_min(1e-12))
            kl = kl + weight * F.kl_div(log_p, truth, reduction="batchmean")
    if threshold_weight > 0:
        kl = kl + threshold_weight * threshold_loss(torch, out["attention"][1], truth, sharpness=threshold_sharpness,
                                                    form=threshold_form)
    return ce, kl


def torch_unique(frames):
    import torch
    unique, inverse = torch.unique(frames, return_inverse=True)
    return unique, inverse


def evaluate(torch, net, part, border, scale, kl_weights=(0.0, 0.0), batch=256, threshold_weight=0.0,
             threshold_form="balanced", threshold_sharpness=2.0, reachable=False):
    """Validation numbers of one part; reachable=True adds attention_accuracy_calibrated, the attention accuracy
    the best temperature of CALIBRATION_TEMPERATURES would give (for --select calibrated)."""
    net.eval()
    probs, maps, loss = [], [], 0.0
    with torch.no_grad():
        for start in range(0, len(part), batch):
            idx = torch.arange(start, min(start + batch, len(part)))
            ids, lengths, feats, frame_of, types, truth = part.batch(idx, scale)
            out = forward_shared(torch, net, ids, lengths, feats, frame_of, border)
            ce, kl = losses(torch, out, types, truth, kl_weights, threshold_weight, threshold_form,
                            threshold_sharpness)
            loss += float(ce + kl) * len(idx)
            probs.append(out["probabilities"])
            maps.append(out["attention"][1])
    predicted = torch.cat(probs).argmax(-1).numpy()
    attention = torch.cat(maps).numpy()
    labels = part.types.numpy()
    truth = part.truth.numpy()
    summary = metrics.attention_summary(truth, attention, labels)
    result = {"type_accuracy": metrics.type_accuracy(predicted, labels), "attention_accuracy": summary["accuracy"],
              "precision": summary["precision"], "recall": summary["recall"], "loss": loss / len(part)}
    if reachable:
        # A(0.5) after a temperature T is A(0.5 ** T) now (the type is left as it is; calibrate_temperature
        # measures it exactly).
        result["attention_accuracy_calibrated"] = max(
            metrics.attention_summary(truth, attention, labels, tau=0.5 ** t)["accuracy"]
            for t in CALIBRATION_TEMPERATURES)
    return result


def divide_attention_scores(torch, layer, temperature):
    """Divides one attention layer's whole score (W_P h + b_P + C * h) by temperature, in place: the layer's map
    becomes softmax(s / T), so its region A(tau) becomes the old map's A(tau ** T) (p_i / max p >= tau <=>
    s_i - max s >= T ln tau). Nothing else in the network changes; the file format does not either."""
    with torch.no_grad():
        layer.score.weight.div_(temperature)
        layer.score.bias.div_(temperature)
        if layer.context is not None:
            layer.context.weight.div_(temperature)


CALIBRATION_TEMPERATURES = tuple(0.5 + 0.125 * i for i in range(21))  # 0.5 .. 3.0


def table_score(table, t):
    return next((typ + att) / 2 for T, typ, att in table if T == t)


def calibrate_temperature(torch, net, val, border, scale, temperatures=CALIBRATION_TEMPERATURES):
    """Chooses the layer-2 temperature with the best validation score ((type + attention accuracy) / 2), folds it
    in and returns (T, [(T, type accuracy, attention accuracy), ...]). Why: a loss can place the attention well
    and still leave its softmax too peaky or too flat for the metric's fixed threshold 0.5 (the metric form of
    the threshold loss: precision 0.90, recall 0.72); the temperature moves the threshold without moving the
    ranking of the regions. T = 1 is kept unless another is better by more than 1e-4. The type answer sees the
    new map too (v = sum p_i V_i), so the score, not the attention alone, decides."""
    layer = net.attention[-1]
    original = {k: t.clone() for k, t in layer.state_dict().items()}
    table, best_t, best_score = [], 1.0, None
    for t in temperatures:
        layer.load_state_dict(original)
        divide_attention_scores(torch, layer, t)
        v = evaluate(torch, net, val, border, scale)
        score = (v["type_accuracy"] + v["attention_accuracy"]) / 2
        table.append((t, round(v["type_accuracy"], 5), round(v["attention_accuracy"], 5)))
        print(f"calibrate: T {t:.3f}  type {v['type_accuracy']:.4f} attention {v['attention_accuracy']:.4f} "
              f"score {score:.4f}", file=sys.stderr, flush=True)
        if best_score is None or score > best_score:
            best_t, best_score = t, score
    if 1.0 in temperatures and best_score <= table_score(table, 1.0) + 1e-4:
        best_t = 1.0
    layer.load_state_dict(original)
    if best_t != 1.0:
        divide_attention_scores(torch, layer, best_t)
    return best_t, table


def evaluate_model(directory, model_path, split="test", features=None, border=0, threads=2):
    """The PyTorch twin of h2rat_eval's main numbers (type accuracy, attention accuracy at tau 0.5) for a
    saved model on one split: tests compare the two to catch a divergence between training and the engine."""
    import torch
    from h2rat_py import model as h2m
    torch.set_num_threads(threads)
    net, info = h2m.load_model(model_path)
    samples = [s for s in dataset.load_index(directory) if s.split == split]
    pairs = dataset.load_or_make_pairs(directory)
    part = Pairs(torch, directory, samples, pairs, info["vocabulary"], dataset.FeatureCache.open(directory, features))
    return evaluate(torch, net, part, border, 1.0)


def random_shifts(torch, truth_of_frame, limit, generator):
    """Per frame, a shift (dy, dx) in [-limit, limit]^2 regions that keeps all of its truth inside the grid."""
    grid = truth_of_frame.reshape(-1, 14, 14) > 0
    rows, cols = grid.any(2), grid.any(1)  # [F, 14]: grid rows / columns the truth touches
    index = torch.arange(14)
    first = lambda m: torch.where(m, index, 14).min(1).values  # noqa: E731
    last = lambda m: torch.where(m, index, -1).max(1).values  # noqa: E731

    def draw(lo, hi):
        return lo + (torch.rand(lo.shape, generator=generator) * (hi - lo + 1)).floor().long()
    dy = draw(-torch.clamp(first(rows), max=limit), torch.clamp(13 - last(rows), max=limit))
    dx = draw(-torch.clamp(first(cols), max=limit), torch.clamp(13 - last(cols), max=limit))
    return dy, dx


def shift_grid(torch, x, dy, dx):
    """x [F, 196, ...] moved on the 14 x 14 grid by (dy[f], dx[f]) regions, zero where nothing moves in."""
    r = torch.arange(14)[None, :, None] - dy[:, None, None]
    c = torch.arange(14)[None, None, :] - dx[:, None, None]
    valid = ((r >= 0) & (r < 14) & (c >= 0) & (c < 14)).reshape(len(dy), 196)
    source = (r.clamp(0, 13) * 14 + c.clamp(0, 13)).reshape(len(dy), 196)
    shape = source.shape + (1,) * (x.dim() - 2)
    moved = torch.gather(x, 1, source.reshape(shape).expand_as(x))
    return moved * valid.reshape(shape).to(x.dtype)


def augment_shift(torch, feats, frame_of, truth, limit, generator):
    """Translation augmentation: pool5 has a 32-pixel stride, so a frame whose content sits k regions over has
    (but for the edges) its features moved by k cells. Each frame of the batch and the truth of its pairs are
    moved by one random shift that loses none of the truth."""
    truth_of_frame = torch.zeros(len(feats), truth.shape[1])
    truth_of_frame[frame_of] = truth
    dy, dx = random_shifts(torch, truth_of_frame, limit, generator)
    return shift_grid(torch, feats, dy, dx), shift_grid(torch, truth, dy[frame_of], dx[frame_of])


def train_epoch(torch, net, optimiser, fit, scale, args, generator, kl_weights):
    """One pass over the fit part; returns the mean loss, cross-entropy and KL term."""
    from h2rat_py import text
    net.train()
    total, total_ce, total_kl, steps = 0.0, 0.0, 0.0, 0
    for idx in fit.frame_batches(torch, args.batch, generator):
        ids, lengths, feats, frame_of, types, truth = fit.batch(idx, scale)
        if args.word_dropout > 0:
            drop = (torch.rand(ids.shape, generator=generator) < args.word_dropout) & (ids > 0)
            ids = torch.where(drop, torch.full_like(ids, text.UNK_ID), ids)
        if args.feature_dropout > 0:
            feats = torch.nn.functional.dropout(feats, args.feature_dropout, training=True)
        if args.shift > 0:
            feats, truth = augment_shift(torch, feats, frame_of, truth, args.shift, generator)
        out = forward_shared(torch, net, ids, lengths, feats, frame_of, args.border)
        ce, kl = losses(torch, out, types, truth, kl_weights, args.threshold_loss, args.threshold_form,
                        args.threshold_sharpness)
        loss = ce + kl
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        total += float(loss)
        total_ce += float(ce)
        total_kl += float(kl)
        steps += 1
    return total / steps, total_ce / steps, total_kl / steps


def train(args):
    import torch
    import torch.nn.functional as F
    from h2rat_py import model as h2m
    from h2rat_py import text

    torch.set_num_threads(args.threads)
    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    started = time.time()

    samples = dataset.load_index(args.directory)
    pairs = dataset.load_or_make_pairs(args.directory, samples, args.per_sample, args.pair_seed)
    train_samples = [s for s in samples if s.split == "train"]
    if not train_samples:
        raise dataset.DatasetError(f"{args.directory}: no samples with split 'train'")
    fit_samples, val_samples = split_validation(train_samples, args.val_fraction, args.seed)
    train_ids = {s.id for s in train_samples}
    train_pairs = [p for p in pairs if p[0] in train_ids]
    vocabulary = text.build_vocabulary([r for _, _, r in train_pairs], min_count=args.min_count)
    initial = None
    if args.init:
        initial = h2m.load_model(args.init)
        vocabulary = extended_vocabulary(initial[1]["vocabulary"], vocabulary)
    cache = dataset.FeatureCache.open(args.directory, args.features)
    fit = Pairs(torch, args.directory, fit_samples, train_pairs, vocabulary, cache)
    val = Pairs(torch, args.directory, val_samples, train_pairs, vocabulary, cache)
    print(f"train.py: {len(fit)} training pairs ({len(fit_samples)} samples on {len(fit.features)} frames), "
          f"{len(val)} validation pairs ({len(val_samples)} samples on {len(val.features)} frames), vocabulary {len(vocabulary)} words, features {cache.tag}"
          + (f", {fit.skipped + val.skipped} pairs without tokens skipped" if fit.skipped + val.skipped else ""),
          file=sys.stderr)

    # Raw pool5 values reach the hundreds and would saturate tanh(W_i F + b_i) at the start. Training on F / rms
    # and exporting W_i / rms gives the engine, which feeds raw F, exactly the trained function.
    rms = fit.rms()
    scale = 1.0 / rms if rms > 0 else 1.0
    if initial is not None:
        net = initialised_from(torch, h2m, initial, vocabulary, scale, args)
        if initial[1]["trunk_sha256"] != cache.meta["trunk_sha256"]:
            raise dataset.DatasetError(f"--init {args.init} was trained on another trunk than the features {cache.tag}")
    else:
        net = h2m.H2RAT(vocab_size=len(vocabulary), embed_dim=args.embed, hidden_dim=args.hidden,
                        attention_dim=args.attention, context_kernel=args.context, position=int(args.position))
    optimiser = torch.optim.Adam(net.parameters(), lr=args.lr, weight_decay=args.weight_decay)
    generator = torch.Generator().manual_seed(args.seed)
    kl_weights = (args.kl, args.kl_layer1)
    # Early stopping on the validation loss (the training objective on held-out seeds) by default. --select
    # score uses (type + attention accuracy) / 2 on the validation seeds instead: with the threshold loss the
    # validation loss stops falling epochs before the attention does (measured: best loss at epoch 9, attention
    # still rising at 14). The score is never the only thing trained on, so an untrained near-uniform map
    # (attention ~0.5, recall 1) cannot win it against a trained epoch.
    def criterion(v):
        if args.select == "loss":
            return v["loss"]
        attention = v["attention_accuracy_calibrated" if args.select == "calibrated" else "attention_accuracy"]
        return -(v["type_accuracy"] + attention) / 2
    best, best_state, best_epoch, history, stale = float("inf"), None, 0, [], 0
    for epoch in range(1, args.epochs + 1):
        net.train()
        t0 = time.time()
        total, total_ce, total_kl = train_epoch(torch, net, optimiser, fit, scale, args, generator, kl_weights)
        v = evaluate(torch, net, val, args.border, scale, kl_weights, threshold_weight=args.threshold_loss,
                     threshold_form=args.threshold_form, threshold_sharpness=args.threshold_sharpness, reachable=True)
        history.append({"epoch": epoch, "loss": total, "cross_entropy": total_ce,
                        "kl": total_kl, "seconds": round(time.time() - t0, 2), **{f"val_{k}": round(x, 5)
                        for k, x in v.items()}})
        print(f"epoch {epoch:3d}  loss {total:.4f} (ce {total_ce:.4f} kl {total_kl:.4f})  "
              f"val loss {v['loss']:.4f} type {v['type_accuracy']:.4f} attention {v['attention_accuracy']:.4f} "
              f"(calibrated {v['attention_accuracy_calibrated']:.4f})  "
              f"{time.time() - t0:.1f} s", file=sys.stderr, flush=True)
        if criterion(v) < best - 1e-6:
            best, best_epoch, stale = criterion(v), epoch, 0
            best_state = {k: t.detach().clone() for k, t in net.state_dict().items()}
        else:
            stale += 1
            if args.plateau_decay < 1 and stale % 2 == 0:
                for group in optimiser.param_groups:
                    group["lr"] *= args.plateau_decay
                print(f"train.py: learning rate now {optimiser.param_groups[0]['lr']:.2e}", file=sys.stderr)
            if stale >= args.patience:
                print(f"train.py: no better validation {args.select} for {args.patience} epochs; stopping",
                      file=sys.stderr)
                break
    net.load_state_dict(best_state)
    temperature, calibration = 1.0, []
    if args.calibrate:
        temperature, calibration = calibrate_temperature(torch, net, val, args.border, scale)
        print(f"train.py: layer-2 attention temperature {temperature:.3f} (chosen on the validation seeds)",
              file=sys.stderr)
    final_val = evaluate(torch, net, val, args.border, scale)
    with torch.no_grad():
        net.image_proj.weight.mul_(scale)
    check = evaluate(torch, net, val, args.border, 1.0)
    if abs(check["type_accuracy"] - final_val["type_accuracy"]) > 0.02:
        raise RuntimeError("folding the feature scale into W_i changed the answers: a bug")
    seconds = time.time() - started

    details = {
        "training.data": json.dumps({
            "directory": os.path.basename(os.path.abspath(args.directory)),
            "index_sha256": sha256_of(os.path.join(args.directory, "index.jsonl")),
            "pairs_sha256": sha256_of(os.path.join(args.directory, "pairs.tsv")),
            "features": cache.tag, "features_isa": cache.meta.get("isa", ""),
            "train_samples": len(fit_samples), "validation_samples": len(val_samples),
            "train_frames": len(fit.features), "validation_frames": len(val.features),
            "train_pairs": len(fit), "validation_pairs": len(val)}),
        "training.command": "/usr/bin/python3 tools/train/train.py " + " ".join(sys.argv[1:]),
        **({"training.init": json.dumps({"file": os.path.basename(args.init), "sha256": sha256_of(args.init),
                                         "vocabulary": len(initial[1]["vocabulary"])})} if initial else {}),
        "training.recipe": json.dumps({
            "loss": "cross_entropy" + (f" + {args.kl} * KL(truth || layer-2 attention)" if args.kl > 0 else "")
            + (f" + {args.kl_layer1} * KL(truth || layer-1 attention)" if args.kl_layer1 > 0 else "")
            + (f" + {args.threshold_loss} * threshold loss ({args.threshold_form}, layer 2)"
               if args.threshold_loss > 0 else ""),
            "optimiser": "Adam", "lr": args.lr, "weight_decay": args.weight_decay, "batch": args.batch,
            "epochs_max": args.epochs, "patience": args.patience, "best_epoch": best_epoch,
            "epochs_run": len(history), "word_dropout": args.word_dropout,
            "feature_dropout": args.feature_dropout, "plateau_decay": args.plateau_decay, "min_count": args.min_count,
            "val_fraction": args.val_fraction, "seed": args.seed, "threads": args.threads,
            "border": args.border, "select": args.select, "threshold_form": args.threshold_form,
            "threshold_sharpness": args.threshold_sharpness, "attention_temperature": temperature,
            "calibration": calibration, "shift": args.shift, "context_kernel": args.context, "position": int(args.position), "feature_rms": round(rms, 4), "torch": torch.__version__, "seconds": round(seconds, 1)}),
        "training.metrics": json.dumps({"validation": {k: round(x, 5) for k, x in final_val.items()}}),
    }
    if args.note:
        details["training.note"] = args.note
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    h2m.save_model(args.out, net, vocabulary, trunk_sha256=cache.meta["trunk_sha256"], border=args.border,
                   metadata=details)
    with open(args.out + ".training.json", "w") as f:
        json.dump({k: (json.loads(v) if v[:1] in "{[" else v) for k, v in details.items()} | {"history": history},
                  f, indent=1)
    print(f"train.py: wrote {args.out} (best epoch {best_epoch} of {len(history)}; validation type accuracy "
          f"{final_val['type_accuracy']:.4f}, attention accuracy {final_val['attention_accuracy']:.4f}) in "
          f"{seconds:.1f} s")
    return 0


def main(argv=None):
    args = parse_args(argv)
    try:
        return train(args)
    except (dataset.DatasetError, ValueError) as e:
        print(f"train.py: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
