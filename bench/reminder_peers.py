#!/usr/bin/python3
"""The reminder path, ours against PyTorch eager and TorchScript on the same model file, in one run.

For each model: the same frame features (seeded random pool5-like values, or --features) are encoded once by
every engine (V and each layer's W_I V: the frame half, not timed), then one reminder (10 words by default)
goes through tokenize -> embedding -> LSTM -> two attention layers -> answer softmax, one thread, and each
engine's per-call median is reported with the ratios. Ours is bench/reminder_bench (Google Benchmark, its
Assess benchmark: the public Workspace::assess, tokenizer included); PyTorch is Debian's torch on OpenBLAS
(checked: the script refuses the reference BLAS, whose matmuls would flatter us), timed from the token ids
(its tokenizer is pure Python and is left out, in PyTorch's favour). PyTorch runs three ways:
  eager (module)  the reference module's own encode_reminder (nn.LSTM on a packed sequence, as trained)
  eager           nn.LSTM on the embedded ids directly (batch 1 needs no packing): the fastest eager form
  TorchScript     the eager path scripted and frozen (torch.jit.script + torch.jit.freeze)
The ratios use the faster of the two eager forms. The answers of every engine are compared with ours. The
PyTorch paths include the model's optional attention terms (position, context convolution) when it has them.
Ours runs W_hh in the --recurrent form (default auto, what the CLIs run); every form (fp32, fp16, bf16, int8)
is timed in the same run, each with its W_hh bytes per reminder and the bandwidth floor of that traffic at the
streaming rate the same binary measures for a buffer of that size. --memory-load runs a process that streams
memory beside both engines the whole time (a controller sharing the machine with other work).

Without --model the script writes random models (seed 0, tools/h2rat_py/model.py) of two sizes: the
trainer's defaults (tools/train/train.py: embed 64, hidden 256, attention 128) and a large one
(embed 300, hidden = attention = 512).

    /usr/bin/python3 bench/reminder_peers.py --build-dir build-perf [--model M.safetensors ...] [--json]
                                             [--recurrent auto|fp32|fp16|bf16|int8] [--memory-load]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402

from h2rat_py import model as h2m  # noqa: E402
from h2rat_py import text  # noqa: E402

REMINDER = "the gripper is too high, lower the arm a bit"  # 10 tokens
WORDS = ("the gripper is too high lower arm a bit your fingers will not close around that cup put it on in "
         "plate grab handle wrong move hand turn wrist rotate box bottle push pull table shelf next to behind "
         "front place red blue green object pick up do are you going lid mug spoon drawer left right low of "
         "bowl knock over").split()
FORMS = ("fp32", "fp16", "bf16", "int8")  # reminder_bench's Assess/<form> and Lstm/<kernel>/<form>
# --memory-load: a second process copying 256 MiB arrays back and forth, so that it streams memory on the other
# core (and evicts the shared L3) while both engines run.
STREAMER = "import numpy as np\na = np.ones(1 << 25)\nb = np.empty_like(a)\nwhile True:\n    np.copyto(b, a)\n"
SIZES = {"trainer": dict(embed_dim=64, hidden_dim=256, attention_dim=128),
         "large": dict(embed_dim=300, hidden_dim=512, attention_dim=512)}


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def cpu_name() -> str:
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return "unknown"


def load_average() -> float:
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def blas_check() -> dict:
    """Which BLAS this torch process mapped, and what a 512^3 sgemm runs at on one thread (per CPU-second)."""
    torch.set_num_threads(1)
    with open("/proc/self/maps") as f:
        libs = sorted({line.split()[-1] for line in f if "blas" in line.lower() and "/" in line})
    a, b = torch.randn(512, 512), torch.randn(512, 512)
    a @ b
    t0 = time.thread_time()  # CPU time: the machine may be shared
    for _ in range(10):
        a @ b
    gflops = 2 * 512 ** 3 * 10 / (time.thread_time() - t0) / 1e9
    return {"libraries": libs, "openblas": any("openblas" in l for l in libs), "sgemm_512_gflops_1thread": gflops}


def write_random_model(path: str, size: str) -> None:
    vocabulary = [text.PAD, text.UNK] + sorted(set(WORDS))
    torch.manual_seed(0)
    net = h2m.H2RAT(vocab_size=len(vocabulary), **SIZES[size])
    h2m.save_model(path, net, vocabulary, "0" * 64,
                   metadata={"h2rat_bench.note": f"bench/reminder_peers.py: random head, {size} size, seed 0"})


def make_features(seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return (np.maximum(rng.standard_normal((196, 512)), 0) * 2).astype(np.float32)


def time_calls(fn, calls: int, warmup: int) -> dict:
    for _ in range(warmup):
        fn()
    samples, cpu = [], []
    for _ in range(calls):
        c0 = time.thread_time_ns()
        t0 = time.perf_counter_ns()
        fn()
        samples.append((time.perf_counter_ns() - t0) / 1000.0)
        cpu.append((time.thread_time_ns() - c0) / 1000.0)
    samples.sort()
    q = lambda p: samples[int(p * (len(samples) - 1))]  # noqa: E731
    return {"median_us": statistics.median(samples), "p10_us": q(0.1), "p90_us": q(0.9),
            "cpu_median_us": statistics.median(cpu), "calls": calls}


class ReminderPath(torch.nn.Module):
    """The reminder half of H2RAT on a frame already encoded (V, W_I V per layer), for TorchScript."""

    def __init__(self, net: h2m.H2RAT, border: int):
        super().__init__()
        self.embedding = net.embedding
        self.lstm = net.lstm
        # The layers' Linear parts only: scripting an AttentionLayer would compile its forward, which computes
        # the frame half too (and calls untyped helpers).
        self.reminder1, self.score1 = net.attention[0].reminder, net.attention[0].score
        self.reminder2, self.score2 = net.attention[1].reminder, net.attention[1].score
        # The optional context term (a K x K convolution over the grid of h): the shipped model has it.
        self.has_context: bool = net.attention[0].context is not None
        self.context1 = net.attention[0].context if self.has_context else torch.nn.Identity()
        self.context2 = net.attention[1].context if self.has_context else torch.nn.Identity()
        self.answer = net.answer
        self.border = border
        self.register_buffer("mask", h2m.border_mask(border) if border > 0 else torch.ones(196))

    def filter(self, p: torch.Tensor) -> torch.Tensor:
        if self.border == 0:
            return p
        kept = p * self.mask
        total = kept.sum(-1, keepdim=True)
        uniform = self.mask / self.mask.sum()
        return torch.where(total > 0, kept / torch.where(total > 0, total, torch.ones_like(total)), uniform)

    def scores1(self, h: torch.Tensor) -> torch.Tensor:
        s = self.score1(h).squeeze(-1)
        if self.has_context:
            s = s + self.context1(h.transpose(1, 2).reshape(h.shape[0], h.shape[2], 14, 14)).reshape(h.shape[0], 196)
        return s

    def scores2(self, h: torch.Tensor) -> torch.Tensor:
        s = self.score2(h).squeeze(-1)
        if self.has_context:
            s = s + self.context2(h.transpose(1, 2).reshape(h.shape[0], h.shape[2], 14, 14)).reshape(h.shape[0], 196)
        return s

    def forward(self, ids: torch.Tensor, V: torch.Tensor, wiv1: torch.Tensor, wiv2: torch.Tensor) -> torch.Tensor:
        _, (h, _) = self.lstm(self.embedding(ids))
        u = h[-1]
        p = F.softmax(self.scores1(torch.tanh(wiv1 + self.reminder1(u)[:, None, :])), dim=-1)
        u = torch.bmm(self.filter(p)[:, None, :], V).squeeze(1) + u
        p = F.softmax(self.scores2(torch.tanh(wiv2 + self.reminder2(u)[:, None, :])), dim=-1)
        u = torch.bmm(self.filter(p)[:, None, :], V).squeeze(1) + u
        return F.softmax(self.answer(u), dim=-1)


def run_ours(bench: str, model: str, features: str, reminder: str, min_time: float, recurrent: str) -> dict:
    cmd = [bench, "--model", model, "--features", features, "--reminder", reminder, "--json",
           f"--benchmark_min_time={min_time}", "--recurrent", recurrent]
    log("  ours: " + " ".join(cmd))
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    report = json.loads(out)
    by_name = {b["name"].split("/min_time")[0]: b for b in report["benchmarks"]}
    return {"context": report["context"], "benchmarks": by_name}


def run_pytorch(model: str, features: np.ndarray, reminder: str, calls: int) -> dict:
    torch.set_num_threads(1)
    net, info = h2m.load_model(model)
    net.eval()
    border = info["border"]
    ids_list = text.encode(text.tokenize(reminder, info["max_tokens"]), info["vocabulary"])
    with torch.inference_mode():
        V = net.encode_frame(torch.from_numpy(features)[None])  # [1, 196, d]: the frame half, not timed
        wiv = [layer.image_term(V) for layer in net.attention]  # W_I V (+ the position term P): per frame
        ids = torch.tensor([ids_list])
        lengths = torch.tensor([len(ids_list)])

        def attention_and_answer(u):
            for layer, w in zip(net.attention, wiv):
                p = F.softmax(layer.scores(torch.tanh(w + layer.reminder(u)[:, None, :])), dim=-1)
                u = torch.bmm(h2m.border_filter(p, border)[:, None, :], V).squeeze(1) + u
            return F.softmax(net.answer(u), dim=-1)

        def eager_module():
            return attention_and_answer(net.encode_reminder(ids, lengths))

        def eager():
            _, (h, _) = net.lstm(net.embedding(ids))
            return attention_and_answer(h[-1])

        scripted = torch.jit.freeze(torch.jit.script(ReminderPath(net, border).eval()))

        def torchscript():
            return scripted(ids, V, wiv[0], wiv[1])

        results = {}
        for name, fn in (("eager_module", eager_module), ("eager", eager), ("torchscript", torchscript)):
            log(f"  PyTorch {name}: {calls} calls")
            results[name] = time_calls(fn, calls, warmup=max(20, calls // 20))
            results[name]["probabilities"] = [float(x) for x in fn()[0]]
    return {"ids": ids_list, "engines": results, "torch": torch.__version__}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default="build", help="where bench/reminder_bench was built")
    ap.add_argument("--model", action="append", help="model file(s); default: random trainer and large sizes")
    ap.add_argument("--reminder", default=REMINDER)
    ap.add_argument("--features", help="196x512 float32 file (region-major); default: seeded random")
    ap.add_argument("--calls", type=int, default=1000, help="timed PyTorch calls per engine and model")
    ap.add_argument("--min-time", type=float, default=1.0, help="Google Benchmark seconds per benchmark")
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    ap.add_argument("--recurrent", default="auto", choices=("auto",) + FORMS,
                    help="the form of W_hh of our headline Assess (every form is timed too)")
    ap.add_argument("--memory-load", action="store_true",
                    help="run a process that streams memory (256 MiB copies) beside both engines the whole time")
    ap.add_argument("--allow-reference-blas", action="store_true",
                    help="run even if torch is not on OpenBLAS (the ratios would then flatter us)")
    args = ap.parse_args()

    bench = os.path.join(args.build_dir, "bench", "reminder_bench")
    if not os.access(bench, os.X_OK):
        log(f"{bench} not found: cmake --build {args.build_dir} --target reminder_bench")
        return 2
    blas = blas_check()
    if not blas["openblas"] and not args.allow_reference_blas:
        log(f"torch is not using OpenBLAS ({blas['libraries']}; sgemm {blas['sgemm_512_gflops_1thread']:.1f} "
            "GFLOP/s): install libopenblas0-pthread or pass --allow-reference-blas")
        return 3
    streamer = None
    if args.memory_load:
        streamer = subprocess.Popen([sys.executable, "-c", STREAMER])
        time.sleep(2.0)  # let it allocate and start streaming
    load_start = load_average()
    work = tempfile.mkdtemp(prefix="h2rat-reminder-peers-")
    features = make_features()
    if args.features:
        features = np.fromfile(args.features, dtype="<f4").reshape(196, 512)
    features_path = os.path.join(work, "features.f32")
    features.astype("<f4").tofile(features_path)
    models = []
    if args.model:
        models = [(os.path.basename(m), m) for m in args.model]
    else:
        for size in SIZES:
            path = os.path.join(work, f"random-{size}.safetensors")
            write_random_model(path, size)
            models.append((f"random {size} (E {SIZES[size]['embed_dim']}, d {SIZES[size]['hidden_dim']}, "
                           f"k {SIZES[size]['attention_dim']})", path))

    report = {"cpu": cpu_name(), "logical_cpus": os.cpu_count(), "load_average_start": load_start,
              "blas": blas, "reminder": args.reminder, "threads": 1, "memory_load": bool(streamer),
              "recurrent_asked": args.recurrent, "models": []}
    for name, path in models:
        log(f"{name}: {path}")
        ours = run_ours(bench, path, features_path, args.reminder, args.min_time, args.recurrent)
        torch_result = run_pytorch(path, features, args.reminder, args.calls)
        ctx, b = ours["context"], ours["benchmarks"]
        assess = b["Assess"]
        our_ids = [int(x) for x in ctx["token_ids"].split()]
        if our_ids != torch_result["ids"]:
            log(f"  token ids differ: ours {our_ids}, PyTorch {torch_result['ids']}")
        our_p = [float(x) for x in ctx["probabilities"].split()]
        engines = torch_result["engines"]
        best_eager = min(("eager", "eager_module"), key=lambda e: engines[e]["median_us"])
        recurrent_kib = int(float(ctx["recurrent_weight_bytes"]) / 1024)
        stream = {k: v for k, v in b.items() if k.startswith("StreamRead/")}
        stream_w = stream.get(f"StreamRead/{max(4, recurrent_kib)}")
        entry = {
            "name": name, "path": path, "dims": ctx["dims"], "tokens": int(ctx["tokens"]), "kernel": ctx["kernel"],
            "recurrent": ctx["recurrent"], "recurrent_choice": ctx["recurrent_choice"],
            "ours": {"median_us": assess["median_us"], "p10_us": assess["p10_us"], "p90_us": assess["p90_us"],
                     "cpu_median_us": assess["cpu_median_us"],
                     "lstm_median_us": b.get(f"Lstm/{ctx['kernel']}", {}).get("median_us"),
                     "attention_median_us": b.get(f"Attention/{ctx['kernel']}", {}).get("median_us"),
                     "lstm_generic_median_us": b.get("Lstm/generic", {}).get("median_us"),
                     "attention_generic_median_us": b.get("Attention/generic", {}).get("median_us"),
                     "encode_frame_median_us": b.get("Encode", {}).get("median_us"),
                     "probabilities": our_p},
            "pytorch": engines,
            "ratio_eager_over_ours": engines[best_eager]["median_us"] / assess["median_us"],
            "ratio_eager_module_over_ours": engines["eager_module"]["median_us"] / assess["median_us"],
            "ratio_torchscript_over_ours": engines["torchscript"]["median_us"] / assess["median_us"],
            "cpu_ratio_eager_over_ours": min(engines[e]["cpu_median_us"] for e in ("eager", "eager_module")) /
                                         assess["cpu_median_us"],
            "cpu_ratio_torchscript_over_ours": engines["torchscript"]["cpu_median_us"] / assess["cpu_median_us"],
            "max_probability_difference": max(abs(a - c) for e in engines.values()
                                               for a, c in zip(e["probabilities"], our_p)),
            "flops_per_reminder": float(ctx["flops_per_reminder"]),
            "weight_bytes_per_reminder": float(ctx["weight_bytes_per_reminder"]),
            "recurrent_weight_bytes": float(ctx["recurrent_weight_bytes"]),
            "lstm_recurrent_GB_per_s": b.get(f"Lstm/{ctx['kernel']}", {}).get("recurrent_GB_per_s"),
            "stream_read_GB_per_s_at_recurrent_size": stream_w["bytes_per_second"] / 1e9 if stream_w else None,
            "stream_read": {k: v["bytes_per_second"] / 1e9 for k, v in stream.items()},
        }
        kern = ctx["kernel"]
        # The LSTM split below is of the form the headline ran (its LSTM, its element-wise step, its W_hh bytes).
        run_form = ctx["recurrent"]
        suffix = "" if run_form == "fp32" else f"/{run_form}"
        one = b.get(f"LstmWords/{kern}{suffix}/1", {}).get("median_us")
        two = b.get(f"LstmWords/{kern}{suffix}/2", {}).get("median_us")
        entry["ours"]["lstm_median_us"] = b.get(f"Lstm/{kern}{suffix}", {}).get("median_us")
        entry["lstm_recurrent_GB_per_s"] = b.get(f"Lstm/{kern}{suffix}", {}).get("recurrent_GB_per_s")
        lstm_us = entry["ours"]["lstm_median_us"]
        passes = int(ctx["recurrent_passes"])
        if one and two and lstm_us and passes > 0:
            # Split the LSTM into W_hh products and element-wise steps (see reminder_bench's LstmWords).
            table = ctx.get("first_word_table") == "yes"
            step_us = (two - one) if table else one
            steps = entry["tokens"] - 1 if table else entry["tokens"]
            products_us = lstm_us - (one if table else 0) - steps * step_us
            entry["ours"]["lstm_step_us"] = step_us
            entry["ours"]["lstm_elementwise_us"] = steps * step_us
            entry["ours"]["lstm_products_us"] = products_us
            entry["recurrent_passes"] = passes
            traffic = entry["recurrent_weight_bytes"] * passes
            entry["lstm_products_GB_per_s"] = traffic / (products_us * 1e-6) / 1e9
            if entry["stream_read_GB_per_s_at_recurrent_size"]:
                bw = entry["stream_read_GB_per_s_at_recurrent_size"]
                entry["bandwidth_floor_us"] = traffic / (bw * 1e9) * 1e6
                entry["lstm_products_fraction_of_stream_bandwidth"] = entry["lstm_products_GB_per_s"] / bw
                entry["assess_over_floor"] = assess["median_us"] / entry["bandwidth_floor_us"]
        # Every form of W_hh: the whole path, its LSTM, its weight bytes and the bandwidth floor of its products.
        best_eager_us = engines[best_eager]["median_us"]
        entry["forms"] = {}
        for form in FORMS:
            a = b.get(f"Assess/{form}")
            if not a:
                continue
            pass_bytes = float(ctx[f"recurrent_pass_bytes_{form}"])
            lstm = b.get(f"Lstm/{kern}" if form == "fp32" else f"Lstm/{kern}/{form}", {})
            sw = stream.get(f"StreamRead/{max(4, int(pass_bytes / 1024))}")
            f = {"median_us": a["median_us"], "cpu_median_us": a["cpu_median_us"], "p90_us": a["p90_us"],
                 "lstm_median_us": lstm.get("median_us"), "recurrent_pass_bytes": pass_bytes,
                 "recurrent_bytes_per_reminder": pass_bytes * passes,
                 "ratio_eager_over_ours": best_eager_us / a["median_us"]}
            if sw:
                f["stream_read_GB_per_s"] = sw["bytes_per_second"] / 1e9
                f["bandwidth_floor_us"] = pass_bytes * passes / sw["bytes_per_second"] * 1e6
            entry["forms"][form] = f
        report["models"].append(entry)
    report["load_average_end"] = load_average()
    if streamer:
        streamer.kill()
        streamer.wait()

    if args.json:
        print(json.dumps(report, indent=1))
        return 0
    print(f"CPU: {report['cpu']}, {report['logical_cpus']} logical CPUs; one thread per engine; "
          f"load average {load_start:.1f} at start, {report['load_average_end']:.1f} at end"
          + ("; a memory-streaming process ran beside both engines" if report["memory_load"] else ""))
    print(f"PyTorch {torch.__version__} on {', '.join(os.path.basename(l) for l in blas['libraries'])} "
          f"(sgemm 512^3, one thread: {blas['sgemm_512_gflops_1thread']:.0f} GFLOP per CPU-second); reminder: "
          f"\"{args.reminder}\"\n")
    print("Wall: per-call median of wall time; CPU: per-call median of the calling thread's CPU time (a call "
          "preempted by another process counts its wait in wall time only).\n")
    print("| model | tokens | ours µs wall (p10-p90) / CPU | PyTorch eager (module) µs wall / CPU | "
          "PyTorch eager µs wall / CPU | TorchScript µs wall / CPU | eager / ours wall, CPU | "
          "TorchScript / ours wall, CPU | max \\|Δp\\| |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in report["models"]:
        o, e = m["ours"], m["pytorch"]
        print(f"| {m['name']} | {m['tokens']} | {o['median_us']:.1f} ({o['p10_us']:.1f}-{o['p90_us']:.1f}) / "
              f"{o['cpu_median_us']:.1f} | {e['eager_module']['median_us']:.0f} / {e['eager_module']['cpu_median_us']:.0f} | "
              f"{e['eager']['median_us']:.0f} / {e['eager']['cpu_median_us']:.0f} | "
              f"{e['torchscript']['median_us']:.0f} / {e['torchscript']['cpu_median_us']:.0f} | "
              f"{m['ratio_eager_over_ours']:.1f}x, {m['cpu_ratio_eager_over_ours']:.1f}x | "
              f"{m['ratio_torchscript_over_ours']:.1f}x, {m['cpu_ratio_torchscript_over_ours']:.1f}x | "
              f"{m['max_probability_difference']:.1e} |")
    print("\n| model | kernel, W_hh form | LSTM µs (W_hh products / element-wise) | attention+answer µs | MFLOP/reminder | "
          "weight MB/reminder | W_hh MiB x passes | W_hh products GB/s | stream read GB/s, W_hh-size buffer | "
          "W_hh traffic at that bandwidth µs | assess / that floor |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for m in report["models"]:
        o = m["ours"]
        print(f"| {m['name']} | {m['kernel']} {m['recurrent']} | {o['lstm_median_us']:.1f} ({o.get('lstm_products_us', 0):.1f} / "
              f"{o.get('lstm_elementwise_us', 0):.1f}) | {o['attention_median_us']:.1f} | "
              f"{m['flops_per_reminder'] / 1e6:.2f} | {m['weight_bytes_per_reminder'] / 1e6:.2f} | "
              f"{m['recurrent_weight_bytes'] / 2**20:.2f} x {m.get('recurrent_passes', 0)} | "
              f"{m.get('lstm_products_GB_per_s', 0):.1f} | "
              f"{m['stream_read_GB_per_s_at_recurrent_size'] or 0:.1f} | {m.get('bandwidth_floor_us', 0):.0f} | "
              f"{m.get('assess_over_floor', 0):.2f} |")
    print("\n| model | W_hh form | assess µs wall / CPU | eager / ours | LSTM µs | W_hh bytes per pass | "
          "W_hh MB per reminder | stream read GB/s at that size | W_hh bandwidth floor µs |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in report["models"]:
        for form, f in m["forms"].items():
            mark = " (auto's)" if form == m["recurrent"] else ""
            print(f"| {m['name']} | {form}{mark} | {f['median_us']:.1f} / {f['cpu_median_us']:.1f} | "
                  f"{f['ratio_eager_over_ours']:.1f}x | {f['lstm_median_us'] or 0:.1f} | {f['recurrent_pass_bytes']:.0f} | "
                  f"{f['recurrent_bytes_per_reminder'] / 1e6:.2f} | {f.get('stream_read_GB_per_s', 0):.1f} | "
                  f"{f.get('bandwidth_floor_us', 0):.1f} |")
        print(f"\n{m['name']}: headline Assess ran {m['recurrent']} ({m['recurrent_choice']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
