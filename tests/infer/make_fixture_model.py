"""Writes a copy of the core's random-weight reference model that names the REAL trunk (the SHA-256 of
third_party_weights/vgg16-trunk.onnx from vgg16-trunk.sha256), so h2rat_infer tests run without
--allow-trunk-mismatch. Weights, vocabulary and correction table are unchanged: the answers are meaningless
(random weights) but exercise every path.

    /usr/bin/python3 tests/infer/make_fixture_model.py OUT.safetensors
    /usr/bin/python3 tests/infer/make_fixture_model.py OUT.safetensors --trainer-dims   # for benchmarks

--trainer-dims writes instead a random head (seed 0) of the trainer's default size (tools/train/train.py:
embed 64, hidden 256, attention 128) with the fixture's vocabulary and correction table, so latency
benchmarks run on a head as big as the shipped one will be.
"""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from h2rat_py import model as h2m  # noqa: E402


def real_trunk_sha256() -> str:
    with open(os.path.join(ROOT, "third_party_weights", "vgg16-trunk.sha256")) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 2 and parts[1] == "vgg16-trunk.onnx":
                return parts[0]
    raise SystemExit("vgg16-trunk.sha256 has no line for vgg16-trunk.onnx")


def main() -> None:
    if len(sys.argv) not in (2, 3) or (len(sys.argv) == 3 and sys.argv[2] != "--trainer-dims"):
        raise SystemExit(__doc__)
    fixture = os.path.join(ROOT, "tests", "core", "fixtures", "reference_model.safetensors")
    if len(sys.argv) == 3:
        import json
        import torch
        _, info = h2m.load_model(fixture)
        torch.manual_seed(0)
        net = h2m.H2RAT(vocab_size=len(info["vocabulary"]), embed_dim=64, hidden_dim=256, attention_dim=128)
        h2m.save_model(sys.argv[1], net, info["vocabulary"], real_trunk_sha256(), border=info["border"],
                       correction_table=info["correction_table"],
                       metadata={"h2rat_fixture.note": "random head of the trainer's default size"})
        return
    tensors, meta = h2m.read_safetensors(fixture)
    meta = dict(meta)
    meta["h2rat.trunk_sha256"] = real_trunk_sha256()
    meta["h2rat_fixture.note"] = "tests/infer/make_fixture_model.py: reference weights, real trunk SHA-256"
    h2m.write_safetensors(sys.argv[1], tensors, meta, "F32")


if __name__ == "__main__":
    main()
