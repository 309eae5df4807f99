#!/usr/bin/env bash
# The VGG16 trunk on every engine we compare, in one run, on the same frames and the same weights:
#   OpenCV dnn fp32 (the reference), oneDNN fp32 / bf16 / int8 direct, our Winograd F(4x4,3x3) fp32, oneDNN's
#   own convolution_winograd (AVX-512 CPUs) and the default (auto) (ours: bench/onednn_trunk_bench),
#   PyTorch (Debian's /usr/bin/python3) channels_last fp32 and bf16 autocast,
#   ONNX Runtime fp32 and static int8 (onnxruntime.quantization) -- pip-installed into a throw-away venv under
#   /tmp by this script only; it is never a dependency of h2rat.
# Prints the CPU, oneDNN's ISA, a table with each engine's wall and CPU time per frame, its speed relative to
# OpenCV dnn fp32, oneDNN direct fp32 and ONNX Runtime fp32 and int8 (by CPU time, the fair measure on a
# shared machine), and its error against OpenCV dnn; --json prints one JSON object instead.
#
#   bench/trunk_peers.sh [--build-dir build] [--threads 2] [--rounds 3] [--images tests/vision/images] [--json]
#                        [--keep-venv]
#
# Run from the source root after building (the bench target needs H2RAT_WITH_ONEDNN). Needs network access to
# PyPI for the venv (set H2RAT_ORT_VENV to an existing venv with onnxruntime to skip the install). Shared
# machines vary between runs by tens of percent: compare engines only within one run.
set -euo pipefail

build_dir=build
threads=2
rounds=3
images=tests/vision/images
json=0
keep_venv=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --images) images=$2; shift 2 ;;
    --json) json=1; shift ;;
    --keep-venv) keep_venv=1; shift ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "trunk_peers.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done

bench="$build_dir/bench/onednn_trunk_bench"
if [[ ! -x "$bench" ]]; then
  echo "trunk_peers.sh: $bench not found: build it (cmake --build $build_dir --target onednn_trunk_bench)" >&2
  exit 2
fi
trunk=${H2RAT_TRUNK:-third_party_weights/vgg16-trunk.onnx}
if [[ ! -f "$trunk" ]]; then
  echo "trunk_peers.sh: no trunk at $trunk: run third_party_weights/get-vgg16-trunk.sh" >&2
  exit 2
fi
python=/usr/bin/python3  # Debian's: it has torch, onnx and numpy

work=$(mktemp -d /tmp/h2rat-trunk-peers.XXXXXX)
venv=${H2RAT_ORT_VENV:-}
cleanup() {
  rm -rf "$work"
  if [[ -z "${H2RAT_ORT_VENV:-}" && $keep_venv -eq 0 && -n "$venv" ]]; then rm -rf "$venv"; fi
}
trap cleanup EXIT

echo "== OpenCV dnn and oneDNN (same frames, $threads threads)" >&2
"$bench" --threads "$threads" --rounds "$rounds" --images "$images" --trunk "$trunk" --json \
  --dump-dir "$work" > "$work/cpp.json"

echo "== PyTorch ($python)" >&2
"$python" bench/onednn_peers.py torch --onnx "$trunk" --dir "$work" --threads "$threads" --rounds "$rounds" \
  > "$work/torch.json" || echo '{"results": []}' > "$work/torch.json"

echo "== ONNX Runtime (throw-away venv)" >&2
if [[ -z "$venv" ]]; then
  venv=$(mktemp -d /tmp/h2rat-ort-venv.XXXXXX)
  # A venv of its own: onnxruntime.quantization needs a newer onnx (and ml_dtypes) than Debian's.
  "$python" -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check onnxruntime onnx ml_dtypes numpy >&2
fi
# Without VNNI, u8 x s8 products saturate in 16 bits (vpmaddubsw): ONNX Runtime's guide then asks for 7-bit
# weights, as our int8 uses; give it the same setting.
reduce_range=""
if ! grep -qE 'avx512_vnni|avx_vnni|amx_int8' /proc/cpuinfo; then reduce_range="--reduce-range"; fi
"$venv/bin/python" bench/onednn_peers.py ort --onnx "$trunk" --dir "$work" --threads "$threads" \
  --rounds "$rounds" $reduce_range > "$work/ort.json" || echo '{"results": []}' > "$work/ort.json"

"$python" - "$work" "$json" <<'PY'
import json, os, sys
work, as_json = sys.argv[1], sys.argv[2] == "1"
run = json.load(open(os.path.join(work, "cpp.json")))
for part in ("torch.json", "ort.json"):
    run["results"] += json.load(open(os.path.join(work, part)))["results"]
ran = [r for r in run["results"] if r.get("ran")]
def cpu_median(engine_prefix, precision, algorithm=None):
    for r in ran:
        if (r["engine"].startswith(engine_prefix) and r["precision"] == precision
                and (algorithm is None or r.get("algorithm") == algorithm)):
            return r["cpu_median_s"]
    return None
opencv, ort_int8 = cpu_median("OpenCV", "fp32"), cpu_median("ONNX Runtime", "int8")
ort_fp32, direct_fp32 = cpu_median("ONNX Runtime", "fp32"), cpu_median("oneDNN", "fp32", "direct")
for r in ran:
    c = r["cpu_median_s"]
    r["speedup_vs_opencv_fp32"] = opencv / c if opencv else None
    r["speedup_vs_onednn_direct_fp32"] = direct_fp32 / c if direct_fp32 else None
    r["speedup_vs_ort_fp32"] = ort_fp32 / c if ort_fp32 else None
    r["speedup_vs_ort_int8"] = ort_int8 / c if ort_int8 else None
if as_json:
    print(json.dumps(run, indent=2))
    sys.exit(0)
print(f"VGG16 trunk (pool5), 448x448, {len(run['frames'])} frames x {run['rounds']} rounds, "
      f"{run['threads']} thread(s), batch 1")
print(f"CPU: {run['cpu']} ({run['simd']}), {run['logical_cpus']} logical CPUs, oneDNN ISA {run['onednn_isa']}, "
      f"1-min load average at start {run['load_average']:.1f}, at end {os.getloadavg()[0]:.1f}")
print()
print("Speed-ups are ratios of CPU seconds per frame (process CPU time, all threads).")
print()
print("| engine | precision | algorithm | wall s/frame median (range) | CPU s/frame | x OpenCV fp32 | "
      "x oneDNN direct fp32 | x ORT fp32 | x ORT int8 | rel L2 vs OpenCV fp32 | note |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
fmt = lambda v: f"{v:.2f}" if v else "-"
for r in run["results"]:
    algorithm = r.get("algorithm", "direct")
    if not r.get("ran"):
        print(f"| {r['engine']} | {r['precision']} | {algorithm} | not run | - | - | - | - | - | - | {r['note']} |")
        continue
    print(f"| {r['engine']} | {r['precision']} | {algorithm} | {r['median_s']:.3f} ({r['min_s']:.3f}-{r['max_s']:.3f}) | "
          f"{r['cpu_median_s']:.3f} | {fmt(r['speedup_vs_opencv_fp32'])} | {fmt(r['speedup_vs_onednn_direct_fp32'])} | "
          f"{fmt(r['speedup_vs_ort_fp32'])} | {fmt(r['speedup_vs_ort_int8'])} | {r['max_rel_l2_vs_opencv']:.2g} | "
          f"{r['note']} |")
PY
