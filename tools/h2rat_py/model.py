"""The H2R-AT head in PyTorch and h2rat's safetensors model format (docs/model-format.md).

The module's state_dict names ARE the tensor names of the file, so a trained H2RAT can be written with
save_model() and loaded by the C++ engine (h2rat::Model::load) without any renaming. The reference tool
(tools/reference/make_reference.py) and the trainer both use this file.

    import sys; sys.path.insert(0, "tools")
    from h2rat_py import model as h2m
    net = h2m.H2RAT(vocab_size=60, embed_dim=32, hidden_dim=64, attention_dim=64)
    h2m.save_model("m.safetensors", net, vocabulary, trunk_sha256="..." )
    net2, info = h2m.load_model("m.safetensors")

Needs /usr/bin/python3 (Debian's python3-torch and numpy).
"""
from __future__ import annotations

import json
import struct
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

CLASSES = ("wrong_action", "wrong_pose", "wrong_region", "wrong_spatial_relation")
FORMAT_VERSION = 1
GRID = 14
REGIONS = GRID * GRID
CHANNELS = 512
REGION_PIXELS = 32
MAX_TOKENS = 32
MAX_BORDER = 6  # a wider ring would leave nothing of the 14x14 grid
NUM_LAYERS = 2
CONTEXT_KERNELS = (0, 3, 5)  # 0 = no context term

_METADATA_KEYS = ("h2rat.format_version", "h2rat.vocabulary", "h2rat.classes", "h2rat.dims",
                  "h2rat.trunk_sha256", "h2rat.border", "h2rat.max_tokens", "h2rat.correction_table")


def border_mask(border: int, dtype=torch.float32) -> torch.Tensor:
    """[196] mask: 0 on the ring of `border` regions along each edge of the 14x14 grid, 1 inside."""
    if not 0 <= border <= MAX_BORDER:
        raise ValueError(f"border {border} is outside [0, {MAX_BORDER}]")
    m = torch.zeros(GRID, GRID, dtype=dtype)
    m[border:GRID - border, border:GRID - border] = 1
    return m.reshape(REGIONS)


def border_filter(p: torch.Tensor, border: int) -> torch.Tensor:
    """Zeroes the border ring of each attention distribution p [..., 196] and renormalises the rest; uniform
    over the inner regions where their mass underflowed to 0 (same rule as the engine)."""
    if border == 0:
        return p
    mask = border_mask(border, p.dtype).to(p.device)
    kept = p * mask
    total = kept.sum(-1, keepdim=True)
    uniform = mask / mask.sum()
    return torch.where(total > 0, kept / torch.where(total > 0, total, torch.ones_like(total)), uniform)


class AttentionLayer(nn.Module):
    """h = tanh(W_I V (+) (W_Q u + b_Q)), p = softmax(W_P h + b_P), u' = sum_i p_i V_i + u.

    Two optional terms (docs/model-format.md, section 2), both zero at initialisation so that a layer starts as
    the paper's: `position` (P [196, k], added to W_I V: lets the query ask for a place in the frame, "the
    left bin") and `context` (a K x K convolution over the 14 x 14 grid of h, added to the score: a region's
    score sees its neighbours', so that the map can cover a whole object instead of its one most telling
    region)."""

    def __init__(self, hidden_dim: int, attention_dim: int, context_kernel: int = 0, position: int = 0):
        super().__init__()
        self.image = nn.Linear(hidden_dim, attention_dim, bias=False)
        self.reminder = nn.Linear(hidden_dim, attention_dim)
        self.score = nn.Linear(attention_dim, 1)
        self.position = nn.Parameter(torch.zeros(REGIONS, attention_dim)) if position else None
        self.context = None
        if context_kernel:
            self.context = nn.Conv2d(attention_dim, 1, context_kernel, padding=context_kernel // 2, bias=False)
            nn.init.zeros_(self.context.weight)

    def image_term(self, V: torch.Tensor) -> torch.Tensor:
        """W_I V (+ P): the frame half of h, [..., 196, k]."""
        x = self.image(V)
        return x if self.position is None else x + self.position

    def scores(self, h: torch.Tensor) -> torch.Tensor:
        """h [B, 196, k] -> the scores [B, 196] before the softmax."""
        s = self.score(h).squeeze(-1)
        if self.context is not None:
            grid = h.transpose(1, 2).reshape(h.shape[0], h.shape[2], GRID, GRID)
            s = s + self.context(grid).reshape(h.shape[0], REGIONS)
        return s

    def forward(self, V: torch.Tensor, u: torch.Tensor, border: int = 0) -> Tuple[torch.Tensor, torch.Tensor]:
        # V [B, 196, d], u [B, d]
        h = torch.tanh(self.image_term(V) + self.reminder(u)[:, None, :])  # [B, 196, k]
        p = F.softmax(self.scores(h), dim=-1)                               # [B, 196]
        p = border_filter(p, border)                                         # before p weights V (as the engine)
        v = torch.bmm(p[:, None, :], V).squeeze(1)                          # [B, d]
        return p, v + u


class H2RAT(nn.Module):
    """Words -> embedding -> LSTM (last hidden = R); frame -> V = tanh(W_i F + b_i); two attention layers;
    answer softmax over CLASSES."""

    def __init__(self, vocab_size: int, embed_dim: int, hidden_dim: int, attention_dim: int,
                 num_layers: int = NUM_LAYERS, context_kernel: int = 0, position: int = 0):
        super().__init__()
        if num_layers != NUM_LAYERS:
            raise ValueError(f"h2rat models have exactly {NUM_LAYERS} attention layers")
        if context_kernel not in CONTEXT_KERNELS or position not in (0, 1):
            raise ValueError(f"context_kernel must be one of {CONTEXT_KERNELS} and position 0 or 1")
        self.dims = dict(vocab_size=vocab_size, embed_dim=embed_dim, hidden_dim=hidden_dim,
                         attention_dim=attention_dim, num_layers=num_layers)
        # The optional terms are named in dims only when used, so a paper-network file is unchanged.
        if context_kernel:
            self.dims["context_kernel"] = context_kernel
        if position:
            self.dims["position"] = position
        self.embedding = nn.Embedding(vocab_size, embed_dim, padding_idx=0)
        self.lstm = nn.LSTM(embed_dim, hidden_dim, num_layers=1, batch_first=True)
        self.image_proj = nn.Linear(CHANNELS, hidden_dim)
        self.attention = nn.ModuleList([AttentionLayer(hidden_dim, attention_dim, context_kernel, position)
                                        for _ in range(num_layers)])
        self.answer = nn.Linear(hidden_dim, len(CLASSES))

    def encode_reminder(self, ids: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
        """ids [B, T] (padded with 0), lengths [B] >= 1 -> R [B, d], the hidden state after each last token."""
        packed = nn.utils.rnn.pack_padded_sequence(self.embedding(ids), lengths.cpu(), batch_first=True,
                                                   enforce_sorted=False)
        _, (h, _) = self.lstm(packed)
        return h[-1]

    def encode_frame(self, features: torch.Tensor) -> torch.Tensor:
        """features [B, 196, 512] region-major pool5 -> V [B, 196, d]."""
        return torch.tanh(self.image_proj(features))

    def forward(self, ids: torch.Tensor, lengths: torch.Tensor, features: torch.Tensor,
                border: int = 0) -> Dict[str, torch.Tensor]:
        R = self.encode_reminder(ids, lengths)
        V = self.encode_frame(features)
        u = R
        maps = []
        for layer in self.attention:
            p, u = layer(V, u, border)
            maps.append(p)
        logits = self.answer(u)
        return {"R": R, "attention": maps, "logits": logits, "probabilities": F.softmax(logits, dim=-1)}


def attended_entity(attention: Sequence[float], region_entity: Sequence[int]) -> int:
    """The entity label with the most attention mass (ties: the lower label), -1 when no region is labelled."""
    mass: Dict[int, float] = {}
    for p, e in zip(attention, region_entity):
        if e >= 0:
            mass[e] = mass.get(e, 0.0) + float(p)
    if not mass:
        return -1
    return min(mass, key=lambda e: (-mass[e], e))


# ---- safetensors -------------------------------------------------------------------------------------------

_DTYPES = {"F32": (np.dtype("<f4"), 4), "F16": (np.dtype("<f2"), 2)}


def write_safetensors(path: str, tensors: Dict[str, np.ndarray], metadata: Dict[str, str],
                      dtype: str = "F32") -> None:
    """Writes tensors (name -> array) in name order, contiguous, with the header padded by spaces to a multiple
    of 8 bytes (safetensors' alignment convention; h2rat's reader accepts any length)."""
    if dtype not in _DTYPES:
        raise ValueError(f"dtype {dtype} not supported (F32, F16)")
    np_dtype, size = _DTYPES[dtype]
    header: Dict[str, object] = {"__metadata__": {k: str(v) for k, v in metadata.items()}}
    blobs = []
    offset = 0
    for name in sorted(tensors):
        a = np.ascontiguousarray(np.asarray(tensors[name], dtype=np.float64).astype(np_dtype))
        if not np.all(np.isfinite(a)):
            raise ValueError(f"tensor {name} has non-finite values")
        blob = a.tobytes()
        header[name] = {"dtype": dtype, "shape": list(a.shape), "data_offsets": [offset, offset + len(blob)]}
        offset += len(blob)
        blobs.append(blob)
    text = json.dumps(header, separators=(",", ":"), ensure_ascii=False).encode("utf-8")
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for blob in blobs:
            f.write(blob)


def read_safetensors(path: str) -> Tuple[Dict[str, np.ndarray], Dict[str, str]]:
    """Reads F32/F16/BF16 safetensors into float32 arrays (a plain reader for tools; the engine's is strict)."""
    with open(path, "rb") as f:
        data = f.read()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + n].decode("utf-8"))
    metadata = header.pop("__metadata__", {})
    body = memoryview(data)[8 + n:]
    tensors = {}
    for name, spec in header.items():
        begin, end = spec["data_offsets"]
        raw = bytes(body[begin:end])
        if spec["dtype"] == "BF16":
            a = (np.frombuffer(raw, "<u2").astype(np.uint32) << 16).view(np.float32)
        else:
            a = np.frombuffer(raw, _DTYPES[spec["dtype"]][0]).astype(np.float32)
        tensors[name] = a.reshape(spec["shape"])
    return tensors, metadata


def expected_shapes(dims: Dict[str, int]) -> Dict[str, Tuple[int, ...]]:
    V, E, H, K = dims["vocab_size"], dims["embed_dim"], dims["hidden_dim"], dims["attention_dim"]
    shapes = {
        "embedding.weight": (V, E), "lstm.weight_ih_l0": (4 * H, E), "lstm.weight_hh_l0": (4 * H, H),
        "lstm.bias_ih_l0": (4 * H,), "lstm.bias_hh_l0": (4 * H,), "image_proj.weight": (H, CHANNELS),
        "image_proj.bias": (H,), "answer.weight": (len(CLASSES), H), "answer.bias": (len(CLASSES),),
    }
    for l in range(dims["num_layers"]):
        p = f"attention.{l}."
        shapes.update({p + "image.weight": (K, H), p + "reminder.weight": (K, H), p + "reminder.bias": (K,),
                       p + "score.weight": (1, K), p + "score.bias": (1,)})
        if dims.get("position", 0):
            shapes[p + "position"] = (REGIONS, K)
        if dims.get("context_kernel", 0):
            C = dims["context_kernel"]
            shapes[p + "context.weight"] = (1, K, C, C)
    return shapes


def check_correction_table(table: dict) -> None:
    if set(table) != {"entities", "corrections", "probabilities"}:
        raise ValueError("correction table needs exactly entities, corrections, probabilities")
    E, C = len(table["entities"]), len(table["corrections"])
    p = np.asarray(table["probabilities"], dtype=np.float64)
    if p.shape != (len(CLASSES), E, C):
        raise ValueError(f"correction probabilities have shape {p.shape}, expected {(len(CLASSES), E, C)}")
    if np.any(p < 0) or np.any(p > 1) or np.any(np.abs(p.sum(-1) - 1) > 1e-3):
        raise ValueError("each correction row must be a probability distribution")


def save_model(path: str, model: H2RAT, vocabulary: Sequence[str], trunk_sha256: str, border: Optional[int] = None,
               max_tokens: Optional[int] = None, correction_table: Optional[dict] = None,
               metadata: Optional[Dict[str, str]] = None, dtype: str = "F32") -> None:
    """Writes `model` in h2rat's format. metadata: extra free-form keys (must not start with 'h2rat.')."""
    from . import text  # the engine's tokenizer rules decide what a valid vocabulary word is
    text.validate_vocabulary(list(vocabulary))
    dims = dict(model.dims)
    if len(vocabulary) != dims["vocab_size"]:
        raise ValueError(f"{len(vocabulary)} words for vocab_size {dims['vocab_size']}")
    if len(trunk_sha256) != 64 or any(c not in "0123456789abcdef" for c in trunk_sha256):
        raise ValueError("trunk_sha256 must be 64 lower-case hex digits")
    tensors = {k: v.detach().cpu().double().numpy() for k, v in model.state_dict().items()}
    shapes = expected_shapes(dims)
    if set(tensors) != set(shapes):
        raise ValueError(f"state_dict names differ from the format: {sorted(set(tensors) ^ set(shapes))}")
    for name, shape in shapes.items():
        if tuple(tensors[name].shape) != shape:
            raise ValueError(f"{name} has shape {tensors[name].shape}, expected {shape}")
    meta = {
        "h2rat.format_version": str(FORMAT_VERSION),
        "h2rat.vocabulary": json.dumps(list(vocabulary), ensure_ascii=False),
        "h2rat.classes": json.dumps(list(CLASSES)),
        "h2rat.dims": json.dumps(dims),
        "h2rat.trunk_sha256": trunk_sha256,
    }
    if border is not None:
        if not 0 <= border <= MAX_BORDER:
            raise ValueError(f"border {border} outside [0, {MAX_BORDER}]")
        meta["h2rat.border"] = str(int(border))
    if max_tokens is not None:
        if not 1 <= max_tokens <= MAX_TOKENS:
            raise ValueError(f"max_tokens {max_tokens} outside [1, {MAX_TOKENS}]")
        meta["h2rat.max_tokens"] = str(int(max_tokens))
    if correction_table is not None:
        check_correction_table(correction_table)
        meta["h2rat.correction_table"] = json.dumps(correction_table)
    for k, v in (metadata or {}).items():
        if k.startswith("h2rat."):
            raise ValueError(f"metadata key {k}: the h2rat. prefix is reserved")
        meta[k] = str(v)
    write_safetensors(path, tensors, meta, dtype)


def load_model(path: str) -> Tuple[H2RAT, dict]:
    """Reads a file written by save_model (or the trainer) back into an H2RAT; info holds the metadata fields."""
    tensors, meta = read_safetensors(path)
    unknown = [k for k in meta if k.startswith("h2rat.") and k not in _METADATA_KEYS]
    if unknown:
        raise ValueError(f"unknown h2rat metadata keys {unknown}")
    if meta.get("h2rat.format_version") != str(FORMAT_VERSION):
        raise ValueError(f"format version {meta.get('h2rat.format_version')} not supported")
    dims = json.loads(meta["h2rat.dims"])
    model = H2RAT(**dims)
    model.load_state_dict({k: torch.from_numpy(np.array(v)) for k, v in tensors.items()}, strict=True)
    info = {
        "vocabulary": json.loads(meta["h2rat.vocabulary"]),
        "classes": json.loads(meta["h2rat.classes"]),
        "dims": dims,
        "trunk_sha256": meta["h2rat.trunk_sha256"],
        "border": int(meta.get("h2rat.border", "0")),
        "max_tokens": int(meta.get("h2rat.max_tokens", str(MAX_TOKENS))),
        "correction_table": json.loads(meta["h2rat.correction_table"]) if "h2rat.correction_table" in meta else None,
        "metadata": {k: v for k, v in meta.items() if not k.startswith("h2rat.")},
    }
    return model, info
