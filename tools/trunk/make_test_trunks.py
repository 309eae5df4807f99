#!/usr/bin/python3
"""Writes the tiny, deliberately wrong trunks the vision tests feed the encoder (tests/vision/fixtures/):
valid ONNX graphs with a correct-looking manifest whose SHA-256 matches, so the only defect is the graph.

  wrong_output.onnx   1x3x448x448 -> 32x32 max pool -> 1x3x14x14 (3 channels, not 512)
  wrong_grid.onnx     1x3x448x448 -> 1x1 conv to 512 channels, 16x16 max pool -> 1x512x28x28 (not 14x14)

  /usr/bin/python3 tools/trunk/make_test_trunks.py [--out tests/vision/fixtures]
"""

import argparse
import hashlib
import json
import os

import numpy as np
from onnx import TensorProto, helper, numpy_helper


def wrong_output():
    pool = helper.make_node("MaxPool", ["image"], ["pool5"], name="pool5", kernel_shape=[32, 32], strides=[32, 32])
    return helper.make_graph([pool], "wrong_output",
                             [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, 448, 448])],
                             [helper.make_tensor_value_info("pool5", TensorProto.FLOAT, [1, 3, 14, 14])])


def wrong_grid():
    w = numpy_helper.from_array(np.full((512, 3, 1, 1), 0.01, np.float32), name="w")
    conv = helper.make_node("Conv", ["image", "w"], ["c"], name="c", kernel_shape=[1, 1])
    pool = helper.make_node("MaxPool", ["c"], ["pool5"], name="pool5", kernel_shape=[16, 16], strides=[16, 16])
    return helper.make_graph([conv, pool], "wrong_grid",
                             [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, 448, 448])],
                             [helper.make_tensor_value_info("pool5", TensorProto.FLOAT, [1, 512, 28, 28])],
                             initializer=[w])


def manifest(onnx_name, sha):
    # Claims what a real trunk claims: the manifest is fine, the graph is not.
    return {
        "format": "h2rat-trunk-manifest/1",
        "name": "test-" + onnx_name,
        "source": {"description": "h2rat test fixture (tools/trunk/make_test_trunks.py)"},
        "licence": "same as h2rat",
        "onnx": {"file": onnx_name, "sha256": sha, "input": "image", "output": "pool5",
                 "input_shape": [1, 3, 448, 448], "output_shape": [1, 512, 14, 14]},
        "preprocessing": {"channel_order": "BGR", "scale": 1.0, "mean": [104.00699, 116.66877, 122.67892],
                          "std": [1.0, 1.0, 1.0], "input_size": 448, "resize": "bilinear", "layout": "NCHW"},
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="tests/vision/fixtures")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name, graph in [("wrong_output.onnx", wrong_output()), ("wrong_grid.onnx", wrong_grid())]:
        model = helper.make_model(graph, producer_name="h2rat make_test_trunks", opset_imports=[
            helper.make_opsetid("", 11)])
        model.ir_version = 6
        data = model.SerializeToString()
        path = os.path.join(args.out, name)
        with open(path, "wb") as f:
            f.write(data)
        with open(path + ".manifest.json", "w") as f:
            json.dump(manifest(name, hashlib.sha256(data).hexdigest()), f, indent=2, sort_keys=True)
            f.write("\n")
        print(f"make_test_trunks: wrote {path} ({len(data)} bytes)")


if __name__ == "__main__":
    main()
