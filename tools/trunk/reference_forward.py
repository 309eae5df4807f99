#!/usr/bin/python3
"""An independent VGG16 pool5 forward pass for h2rat's parity tests and benchmark.

It reads the weights straight from the original file (the HED .h5, or a torchvision .pth), NOT from the
exported ONNX, decodes the PNGs with its own reader and runs PyTorch's conv2d / relu / max_pool2d, so it
shares nothing with the C++ encoders but the manifest's preprocessing numbers.

  # features of each image, float32 (14, 14, 512) region-major, as h2rat_infer --dump-features writes them
  /usr/bin/python3 tools/trunk/reference_forward.py --weights third_party_weights/hed_bsds500.weights.h5 \
      --manifest third_party_weights/vgg16-trunk.onnx.manifest.json --out-dir /tmp/ref a.png b.png

  # time per 448x448 frame (one JSON line on stdout)
  /usr/bin/python3 tools/trunk/reference_forward.py --weights ... --manifest ... --benchmark 5 --threads 2

Images must already be input_size x input_size (448): this reference does not resize, so that the
comparison tests the trunk, not two resampling implementations.
"""

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vgg16_layout  # noqa: E402
from png_io import read_png  # noqa: E402


def load_preprocessing(manifest_path):
    with open(manifest_path) as f:
        p = json.load(f)["preprocessing"]
    return p


def preprocess(image, p):
    """numpy image as read_png returns it (grey, RGB or RGBA; 8 or 16 bit) -> float32 1x3xSxS."""
    if image.dtype == np.uint16:
        image = np.rint(image / 257.0)
    image = image.astype(np.float64)
    if image.ndim == 2:
        image = np.repeat(image[..., None], 3, axis=2)
    image = image[..., :3]  # drop alpha
    if p["channel_order"] == "BGR":
        image = image[..., ::-1]  # PNG stores RGB
    size = p["input_size"]
    if image.shape[:2] != (size, size):
        raise SystemExit(f"reference_forward: image is {image.shape[1]}x{image.shape[0]}, need {size}x{size}")
    mean = np.asarray(p["mean"], np.float64)
    std = np.asarray(p["std"], np.float64)
    x = (image * p["scale"] - mean) / std
    return torch.from_numpy(np.ascontiguousarray(x.transpose(2, 0, 1)[None]).astype(np.float32))


class Vgg16Pool5:
    def __init__(self, layers):
        self.convs = [(name, torch.from_numpy(w), torch.from_numpy(b)) for name, w, b in layers]

    @torch.no_grad()
    def __call__(self, x):
        i = 0
        for _, count in vgg16_layout.BLOCKS:
            for _ in range(count):
                _, w, b = self.convs[i]
                x = F.relu(F.conv2d(x, w, b, stride=1, padding=1))
                i += 1
            x = F.max_pool2d(x, kernel_size=2, stride=2)
        return x


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--weights", required=True)
    ap.add_argument("--weights-format", default="hed-h5", choices=["hed-h5", "torchvision-pth"])
    ap.add_argument("--manifest", required=True, help="the trunk manifest (for its preprocessing)")
    ap.add_argument("--out-dir", help="write <image name>.npy here")
    ap.add_argument("--threads", type=int, default=0, help="PyTorch threads (0 = its default)")
    ap.add_argument("--benchmark", type=int, default=0, metavar="ROUNDS",
                    help="time ROUNDS forward passes of one 448x448 frame (after one warm-up)")
    ap.add_argument("images", nargs="*")
    args = ap.parse_args()

    if args.threads > 0:
        torch.set_num_threads(args.threads)
    try:
        net = Vgg16Pool5(vgg16_layout.read_vgg16(args.weights, args.weights_format))
        p = load_preprocessing(args.manifest)
    except (OSError, ValueError, KeyError) as e:
        raise SystemExit(f"reference_forward: {e}")

    if args.benchmark > 0:
        size = p["input_size"]
        x = torch.from_numpy(np.random.default_rng(0).uniform(-120, 140, (1, 3, size, size)).astype(np.float32))
        net(x)
        times, cpu_times = [], []
        for _ in range(args.benchmark):
            start, cpu_start = time.perf_counter(), time.process_time()
            net(x)
            times.append(time.perf_counter() - start)
            cpu_times.append(time.process_time() - cpu_start)
        print(json.dumps({"engine": f"pytorch {torch.__version__}", "threads": torch.get_num_threads(),
                          "rounds": args.benchmark, "median_s": statistics.median(times),
                          "min_s": min(times), "max_s": max(times), "times_s": times,
                          "cpu_times_s": cpu_times}))
        return

    if not args.out_dir or not args.images:
        raise SystemExit("reference_forward: give --out-dir and images (or --benchmark)")
    os.makedirs(args.out_dir, exist_ok=True)
    for path in args.images:
        try:
            image = read_png(path)
        except (OSError, ValueError) as e:
            raise SystemExit(f"reference_forward: {e}")
        out = net(preprocess(image, p))
        if tuple(out.shape) != vgg16_layout.OUTPUT_SHAPE:
            raise SystemExit(f"reference_forward: output {tuple(out.shape)}")
        features = np.ascontiguousarray(out[0].numpy().transpose(1, 2, 0))  # (14, 14, 512) region-major
        name = os.path.splitext(os.path.basename(path))[0]
        np.save(os.path.join(args.out_dir, name + ".npy"), features.astype(np.float32))
        print(f"reference_forward: {path} -> {name}.npy (mean {features.mean():.4f})")


if __name__ == "__main__":
    main()
