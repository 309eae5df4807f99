#!/usr/bin/python3
"""End-to-end test of the training pipeline on a tiny SYNTHETIC dataset (ctest label slow):
make_synthetic_dataset (4 cases, one per type, sharing 8 frames) -> h2rat_extract (interrupted with --limit, resumed, stale cache refused) ->
train.py (a few epochs) -> h2rat_eval --json (the C++ engine loads the exported model) -> checks that the
type accuracy is well above chance (0.25) and that the JSON has the documented schema.

    /usr/bin/python3 tests/train/pipeline_test.py --extract BIN --eval BIN --work DIR
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PY = "/usr/bin/python3"
CASES = "K-A1,K-P1,K-R1,K-S1"  # one case per type


def run(cmd, expect_ok=True):
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    print(f"$ {' '.join(cmd)}  ({time.time() - t0:.1f} s, rc {p.returncode})")
    if expect_ok and p.returncode != 0:
        print(p.stdout, p.stderr, sep="\n")
        raise SystemExit(f"FAILED: {cmd[0]} exited with {p.returncode}")
    return p


def check(condition, message):
    if not condition:
        raise SystemExit(f"FAILED: {message}")
    print(f"ok: {message}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--extract", required=True)
    ap.add_argument("--eval", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    data = os.path.join(args.work, "synthetic")
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)

    run([PY, os.path.join(ROOT, "tools/train/make_synthetic_dataset.py"), "--out", data, "--per-case", "8",
         "--seed", "3", "--cases", CASES])
    run([PY, os.path.join(ROOT, "tools/train/make_pairs.py"), data, "--per-sample", "20"])

    # Interrupted extraction (--limit), then resumed: the second run encodes only the rest.
    run([args.extract, data, "--limit", "3"])
    # What a kill between a row's data and its line leaves: a partial row in the .f16, half a line in the list.
    tag0 = [n[:-5] for n in os.listdir(os.path.join(data, "features")) if n.endswith(".json")][0]
    with open(os.path.join(data, "features", tag0 + ".f16"), "ab") as f:
        f.write(b"\x01" * 5000)
    with open(os.path.join(data, "features", tag0 + ".frames.tsv"), "a") as f:
        f.write("frames/synthetic-kitchen-00")
    p = run([args.extract, data])
    check(" 3 cached, 5 to encode" in p.stderr, "extraction resumes after the rows already cached")
    tags = sorted(n[:-5] for n in os.listdir(os.path.join(data, "features")) if n.endswith(".json"))
    check(len(tags) == 1, f"one cache written ({tags})")
    meta_path = os.path.join(data, "features", tags[0] + ".json")
    meta = json.load(open(meta_path))
    check(meta["complete"] and meta["frames"] == 8, "the cache is complete with 8 frames")
    check(os.path.getsize(os.path.join(data, "features", tags[0] + ".f16")) == 8 * 196 * 512 * 2,
          "the .f16 file holds 8 rows of 196 x 512 halves")
    # A cache made with another trunk is refused, not silently reused.
    stale = dict(meta, trunk_sha256="0" * 64)
    json.dump(stale, open(meta_path, "w"))
    p = run([args.extract, data], expect_ok=False)
    check(p.returncode != 0 and "stale" in p.stderr, "a cache of another trunk is refused")
    json.dump(meta, open(meta_path, "w"))

    model = os.path.join(args.work, "synthetic.safetensors")
    run([PY, os.path.join(ROOT, "tools/train/train.py"), data, "--out", model, "--epochs", "30", "--patience", "30", "--batch", "32",
         "--hidden", "64", "--attention", "32", "--embed", "32", "--val-fraction", "0.25", "--kl", "1",
         "--note", "synthetic pipeline test data; not a model of the robot"])
    plot = os.path.join(args.work, "pr.png")
    p = run([args.eval, data, "--model", model, "--json", "--plot", plot])
    r = json.loads(p.stdout)
    for key in ("type_accuracy", "attention_accuracy", "precision", "recall", "per_type", "confusion",
                "border_filter", "reference", "pr_curve"):
        check(key in r, f"--json has '{key}'")
    check(set(r["per_type"]) == {"wrong_action", "wrong_pose", "wrong_region", "wrong_spatial_relation"},
          "per_type has the four types")
    check(sum(map(sum, r["confusion"])) == r["pairs"] == 320,
          "the confusion counts every test pair (4 frames x 4 cases x 20 reminders)")
    check(abs(r["reference"]["uniform"]["recall"] - 1) < 1e-12, "the uniform reference has recall 1")
    check(r["reference"]["all_objects"] is not None, "the all-objects reference is computed from the truth boxes")
    check(len(r["pr_curve"]["tau"]) == 21, "P-R curves over tau in 0.05 steps")
    check(os.path.getsize(plot) > 10000, "the P-R PNG is written")
    print(f"type accuracy {r['type_accuracy']:.3f}, attention accuracy {r['attention_accuracy']:.3f} "
          f"(uniform {r['reference']['uniform']['attention_accuracy']:.3f})")
    check(r["type_accuracy"] >= 0.5, "type accuracy well above chance (0.25) on the test split")
    # The engine (C++) and the trainer's PyTorch forward agree on the exported model, border off and on.
    sys.path.insert(0, os.path.join(ROOT, "tools", "train"))
    sys.path.insert(0, os.path.join(ROOT, "tools"))
    import train
    for name, cond in r["border_filter"].items():
        py = train.evaluate_model(data, model, "test", border=cond["border"], threads=1)
        for key in ("type_accuracy", "attention_accuracy"):
            check(abs(py[key] - cond[key]) <= 0.01, f"border {name}: engine {key} {cond[key]:.4f} = PyTorch "
                  f"{py[key]:.4f} (within 0.01)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
