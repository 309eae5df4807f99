"""The evaluation metrics, in numpy (the trainer's validation; h2rat_eval has the C++ twin in
apps/h2rat_eval/attention_metric.cpp, and tests/train checks both on the same hand-made cases).

Attention transfer as the H2R-AT paper measures it, per sample:
    H = regions whose truth is >= 0.5 x its maximum            (the human region)
    A(tau) = regions whose attention is >= tau x its maximum   (the robot region)
    precision = |A n H| / |A|, recall = |A n H| / |H|
averaged per type; accuracy = (mean precision + mean recall) / 2 at tau = 0.5. "Overall" numbers are the mean
over the types present (each type weighs the same, however many samples it has).
"""
from __future__ import annotations

from typing import Dict, Sequence

import numpy as np

TAUS = tuple(k / 20 for k in range(21))  # 0.00, 0.05, ..., 1.00 (k/20 so that 0.5 is exact)


HUMAN_FRACTION = 0.5  # H = regions whose truth is >= this x its maximum


def human_region(truth):
    """The human region H of each row of truth [N, 196] as a boolean array; numpy arrays or torch tensors (the
    trainer's metric loss uses the same rule as the evaluation)."""
    peak = truth.max(axis=1, keepdims=True) if isinstance(truth, np.ndarray) else truth.amax(1, keepdim=True)
    return truth >= HUMAN_FRACTION * peak


def precision_recall(truth: np.ndarray, attention: np.ndarray, tau: float = 0.5):
    """truth, attention: [N, 196] (any positive scale). Returns precision [N], recall [N]."""
    truth = np.asarray(truth, np.float64)
    attention = np.asarray(attention, np.float64)
    H = human_region(truth)
    A = attention >= tau * attention.max(axis=1, keepdims=True)
    both = (A & H).sum(axis=1)
    return both / np.maximum(A.sum(axis=1), 1), both / np.maximum(H.sum(axis=1), 1)


def attention_summary(truth, attention, types: Sequence[int], num_types: int = 4, tau: float = 0.5) -> Dict:
    p, r = precision_recall(truth, attention, tau)
    types = np.asarray(types)
    per_type = {}
    for t in range(num_types):
        m = types == t
        if m.any():
            per_type[t] = {"precision": float(p[m].mean()), "recall": float(r[m].mean()),
                           "accuracy": float((p[m].mean() + r[m].mean()) / 2), "samples": int(m.sum())}
    P = float(np.mean([v["precision"] for v in per_type.values()]))
    R = float(np.mean([v["recall"] for v in per_type.values()]))
    return {"precision": P, "recall": R, "accuracy": (P + R) / 2, "per_type": per_type}


def type_accuracy(predicted: Sequence[int], labels: Sequence[int]) -> float:
    predicted, labels = np.asarray(predicted), np.asarray(labels)
    return float((predicted == labels).mean()) if len(labels) else 0.0
