#!/usr/bin/python3
"""Writes the seed corpus of fuzz_safetensors (fuzz/corpus/safetensors/): small well-formed files of every
dtype plus a few near-misses, so the fuzzer starts inside the format instead of guessing its framing.
The seeds of fuzz_model_loader (fuzz/corpus/model_loader/) are real, tiny h2rat models (hidden width 2, so a
file is a few KiB) written by tools/h2rat_py/model.py, in F32 and F16, with and without the optional metadata.

    /usr/bin/python3 fuzz/make_seed_corpus.py
"""
import json
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def safetensors(tensors, metadata=None, pad_to=8):
    """tensors: list of (name, dtype, shape, raw bytes). Offsets are laid out contiguously in list order."""
    header, data, offset = {}, b"", 0
    for name, dtype, shape, raw in tensors:
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [offset, offset + len(raw)]}
        data += raw
        offset += len(raw)
    if metadata is not None:
        header["__metadata__"] = metadata
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % pad_to)
    return struct.pack("<Q", len(text)) + text + data


def f32(values):
    return struct.pack(f"<{len(values)}f", *values)


def f16(values):
    return struct.pack(f"<{len(values)}e", *values)


def bf16(values):
    return b"".join(struct.pack("<I", struct.unpack("<I", struct.pack("<f", v))[0])[2:] for v in values)


def model_seeds(out):
    sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tools"))
    import torch
    from h2rat_py import model as h2m

    torch.manual_seed(5)
    vocabulary = ["<pad>", "<unk>", "grab", "the", "cup", "do", "not", "push"]
    net = h2m.H2RAT(vocab_size=len(vocabulary), embed_dim=2, hidden_dim=2, attention_dim=2)
    sha = "0" * 63 + "1"
    table = {"entities": ["cup", "mug"], "corrections": ["grasp", "lift", "rotate"],
             "probabilities": [[[0.5, 0.25, 0.25], [1.0, 0.0, 0.0]]] * len(h2m.CLASSES)}
    variants = {
        "tiny-f32.safetensors": dict(dtype="F32"),
        "tiny-f16.safetensors": dict(dtype="F16"),
        "tiny-f32-border-table.safetensors": dict(dtype="F32", border=1, max_tokens=8, correction_table=table,
                                                  metadata={"note": "fuzz seed"}),
    }
    os.makedirs(out, exist_ok=True)
    for name, options in variants.items():
        h2m.save_model(os.path.join(out, name), net, vocabulary, sha, **options)
    return len(variants)


def main():
    out = os.path.join(HERE, "corpus", "safetensors")
    os.makedirs(out, exist_ok=True)
    seeds = {
        "empty-header.safetensors": safetensors([]),
        "f32-matrix.safetensors": safetensors([("w", "F32", [2, 3], f32([1, 2, 3, 4, 5, 6]))]),
        "f16-bf16.safetensors": safetensors([("a", "F16", [4], f16([0.5, -1, 65504, 0])),
                                             ("b", "BF16", [2, 1], bf16([3.0, -0.25]))]),
        "scalar-and-empty.safetensors": safetensors([("s", "F32", [], f32([7])), ("z", "F32", [0, 5], b"")]),
        "metadata.safetensors": safetensors([("embedding.weight", "F32", [3, 2], f32([0.1] * 6))],
                                            {"h2rat.vocabulary": '["<pad>","<unk>","cup"]', "note": "seed"}),
        "three-tensors.safetensors": safetensors([("x", "F32", [1], f32([1])), ("y", "F16", [3], f16([1, 2, 3])),
                                                  ("zz", "F32", [2, 2], f32([0, 1, 2, 3]))]),
        # Near-misses: the fuzzer mutates these across the format's checks.
        "truncated-data.safetensors": safetensors([("x", "F32", [2], f32([1, 2]))])[:-4],
        "truncated-header.safetensors": safetensors([("x", "F32", [1], f32([1]))])[:12],
    }
    for name, data in seeds.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)
    print(f"wrote {len(seeds)} seeds to {out}")
    models = os.path.join(HERE, "corpus", "model_loader")
    print(f"wrote {model_seeds(models)} seeds to {models}")


if __name__ == "__main__":
    sys.exit(main())
