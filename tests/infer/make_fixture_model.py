"""Writes a copy of the core's random-weight reference model that names the REAL trunk (the SHA-256 of
third_party_weights/vgg16-trunk.onnx from vgg16-trunk.sha256), so h2rat_infer tests run without
--allow-trunk-mismatch. Weights, vocabulary and correction table are unchanged: the answers are meaningless
(random weights) but exercise every path.

    /usr/bin/python3 tests/infer/make_fixture_model.py OUT.safetensors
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
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    tensors, meta = h2m.read_safetensors(os.path.join(ROOT, "tests", "core", "fixtures", "reference_model.safetensors"))
    meta = dict(meta)
    meta["h2rat.trunk_sha256"] = real_trunk_sha256()
    meta["h2rat_fixture.note"] = "tests/infer/make_fixture_model.py: reference weights, real trunk SHA-256"
    h2m.write_safetensors(sys.argv[1], tensors, meta, "F32")


if __name__ == "__main__":
    main()
