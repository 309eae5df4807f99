#!/usr/bin/python3
"""Times PyTorch or ONNX Runtime on the VGG16 trunk, on the frames onednn_trunk_bench preprocessed.

Run by bench/trunk_peers.sh, which gives every engine the same inputs (inputs.f32, N x 3 x 448 x 448, written
by onednn_trunk_bench --dump-dir) and the same weights (the trunk ONNX), and checks each against OpenCV dnn's
features (reference.f32, N x 196 x 512, region-major). Prints one JSON object: a list of results.

  /usr/bin/python3 bench/onednn_peers.py torch --onnx T --dir D --threads 2 --rounds 3
  <venv>/bin/python bench/onednn_peers.py ort --onnx T --dir D --threads 2 --rounds 3 [--reduce-range]

torch: Debian's PyTorch, channels_last, fp32 and bf16 autocast. ort: ONNX Runtime (installed only into the
script's throw-away venv), fp32 and static int8 (onnxruntime.quantization, QDQ, per-channel s8 weights, u8
activations, MinMax calibration on the same frames, as our int8 calibration uses).
"""

import argparse
import json
import os
import sys
import time

import numpy as np

FRAME = 448
FEATURES = (196, 512)


def load(directory):
    inputs = np.fromfile(os.path.join(directory, "inputs.f32"), dtype=np.float32).reshape(-1, 3, FRAME, FRAME)
    reference = np.fromfile(os.path.join(directory, "reference.f32"), dtype=np.float32).reshape(-1, *FEATURES)
    if len(inputs) != len(reference) or len(inputs) == 0:
        sys.exit(f"onednn_peers.py: {directory}: {len(inputs)} inputs, {len(reference)} references")
    return inputs, reference


def rel_l2(a, b):
    return float(np.linalg.norm(a.astype(np.float64) - b) / max(np.linalg.norm(b.astype(np.float64)), 1e-30))


def region_major(nchw):
    """1 x 512 x 14 x 14 -> 196 x 512, the layout the engine hands the head."""
    return np.ascontiguousarray(np.asarray(nchw).reshape(512, 196).T)


def time_engine(name, precision, run, inputs, reference, rounds, note=""):
    """run(frame 3x448x448) -> 196x512. One warm-up pass over the frames, then `rounds` timed passes."""
    errors = [rel_l2(run(x), r) for x, r in zip(inputs, reference)]
    times, cpu = [], []
    for _ in range(rounds):
        for x in inputs:
            cpu_start, start = time.process_time(), time.perf_counter()
            run(x)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - cpu_start)
    print(f"{name} {precision}: median {np.median(times):.3f} s per frame", file=sys.stderr)
    return {"engine": name, "precision": precision, "ran": True, "median_s": float(np.median(times)),
            "min_s": float(min(times)), "max_s": float(max(times)), "cpu_median_s": float(np.median(cpu)),
            "max_rel_l2_vs_opencv": max(errors), "note": note}


def not_run(name, precision, why):
    print(f"{name} {precision}: not run: {why}", file=sys.stderr)
    return {"engine": name, "precision": precision, "ran": False, "note": why}


def cpu_has_native_bf16():
    with open("/proc/cpuinfo") as f:
        flags = next((line.split(":", 1)[1].split() for line in f if line.startswith("flags")), [])
    return "avx512_bf16" in flags or "amx_bf16" in flags


def torch_model(onnx_path):
    """The trunk as torch modules, built node by node from the ONNX graph and its initializers."""
    import onnx
    import torch
    from onnx import numpy_helper

    model = onnx.load(onnx_path)
    weights = {t.name: numpy_helper.to_array(t) for t in model.graph.initializer}
    layers = []
    for node in model.graph.node:
        attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
        if node.op_type == "Conv":
            w = weights[node.input[1]]
            conv = torch.nn.Conv2d(w.shape[1], w.shape[0], tuple(w.shape[2:]), padding=tuple(attrs["pads"][:2]))
            conv.weight.data = torch.from_numpy(w.copy())
            conv.bias.data = torch.from_numpy(weights[node.input[2]].copy())
            layers.append(conv)
        elif node.op_type == "Relu":
            layers.append(torch.nn.ReLU())
        elif node.op_type == "MaxPool":
            layers.append(torch.nn.MaxPool2d(tuple(attrs["kernel_shape"]), tuple(attrs["strides"])))
        else:
            raise ValueError(f"unexpected ONNX node {node.op_type}")
    return torch.nn.Sequential(*layers).eval()


def run_torch(args, inputs, reference):
    import torch

    torch.set_num_threads(args.threads)
    name = f"PyTorch {torch.__version__}"
    model = torch_model(args.onnx).to(memory_format=torch.channels_last)
    results = []

    def fp32(x):
        with torch.inference_mode():
            t = torch.from_numpy(x[None]).contiguous(memory_format=torch.channels_last)
            return region_major(model(t).float().contiguous().numpy())

    def bf16(x):
        with torch.inference_mode(), torch.autocast(device_type="cpu", dtype=torch.bfloat16):
            t = torch.from_numpy(x[None]).contiguous(memory_format=torch.channels_last)
            return region_major(model(t).float().contiguous().numpy())

    results.append(time_engine(name, "fp32", fp32, inputs, reference, args.rounds, "channels_last"))
    if not cpu_has_native_bf16() and not args.emulated_bf16:
        # Without bf16 hardware, autocast runs emulated kernels many times slower than fp32: not a setting
        # anyone would deploy, and minutes of benchmark. --emulated-bf16 times it anyway.
        results.append(not_run(name, "bf16", "no native bf16 on this CPU (avx512_bf16/amx_bf16); "
                                             "--emulated-bf16 times the emulation"))
        return results
    try:
        results.append(time_engine(name, "bf16", bf16, inputs, reference, args.rounds,
                                   "channels_last, autocast bf16"))
    except Exception as e:  # a CPU or build without bf16 kernels
        results.append(not_run(name, "bf16", f"autocast bf16 failed: {e}"))
    return results


def run_ort(args, inputs, reference):
    import onnxruntime as ort
    from onnxruntime import quantization as q

    name = f"ONNX Runtime {ort.__version__}"
    options = ort.SessionOptions()
    options.intra_op_num_threads = args.threads
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL

    def runner(path):
        session = ort.InferenceSession(path, options, providers=["CPUExecutionProvider"])
        input_name = session.get_inputs()[0].name
        return lambda x: region_major(session.run(None, {input_name: x[None]})[0])

    results = [time_engine(name, "fp32", runner(args.onnx), inputs, reference, args.rounds)]

    class Frames(q.CalibrationDataReader):
        def __init__(self, input_name):
            self.items = iter([{input_name: x[None]} for x in inputs])

        def get_next(self):
            return next(self.items, None)

    int8_path = os.path.join(args.dir, "trunk.int8.onnx")
    input_name = ort.InferenceSession(args.onnx, providers=["CPUExecutionProvider"]).get_inputs()[0].name
    print(f"{name}: static int8 quantization (calibrating on {len(inputs)} frames)...", file=sys.stderr)
    try:
        # Per-channel QDQ needs DequantizeLinear's axis (opset 13); the trunk is opset 11. Same weights.
        import onnx
        from onnx import version_converter
        opset13_path = os.path.join(args.dir, "trunk.opset13.onnx")
        onnx.save(version_converter.convert_version(onnx.load(args.onnx), 13), opset13_path)
        q.quantize_static(opset13_path, int8_path, Frames(input_name), quant_format=q.QuantFormat.QDQ,
                          per_channel=True, reduce_range=args.reduce_range, activation_type=q.QuantType.QUInt8,
                          weight_type=q.QuantType.QInt8, calibrate_method=q.CalibrationMethod.MinMax)
        note = "static QDQ, per-channel s8 weights" + (" (7-bit: no VNNI)" if args.reduce_range else "") + \
               ", u8 activations, MinMax on the same frames"
        results.append(time_engine(name, "int8", runner(int8_path), inputs, reference, args.rounds, note))
    except Exception as e:
        results.append(not_run(name, "int8", f"quantize_static failed: {e}"))
    return results


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("engine", choices=["torch", "ort"])
    parser.add_argument("--onnx", required=True)
    parser.add_argument("--dir", required=True, help="holds inputs.f32 and reference.f32")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--emulated-bf16", action="store_true", help="time PyTorch bf16 without bf16 hardware")
    parser.add_argument("--reduce-range", action="store_true", help="7-bit int8 weights (CPUs without VNNI)")
    args = parser.parse_args()
    inputs, reference = load(args.dir)
    results = run_torch(args, inputs, reference) if args.engine == "torch" else run_ort(args, inputs, reference)
    print(json.dumps({"results": results}))


if __name__ == "__main__":
    main()
