#!/usr/bin/python3
"""Trains the two first recipes of the model card (type labels only; type labels + KL supervision of the layer-2
attention) and keeps the one that scores better on the VALIDATION part of the train split (never the test
split): score = (type accuracy + attention accuracy) / 2.

    /usr/bin/python3 tools/train/make_model.py DIR --out models/h2rat-jaco.safetensors [--kl 1.0] [train.py options]

Writes OUT (and OUT.training.json) from the better run, leaves both candidates beside it as
OUT.ce.safetensors / OUT.kl.safetensors, and prints the comparison and the h2rat_eval command to run.
"""
import json
import os
import shutil
import subprocess
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--out" not in argv or "-h" in argv or "--help" in argv:
        print(__doc__)
        return 0 if ("-h" in argv or "--help" in argv) else 2
    i = argv.index("--out")
    out = argv[i + 1]
    rest = argv[:i] + argv[i + 2:]
    kl = "1.0"
    if "--kl" in rest:
        j = rest.index("--kl")
        kl = rest[j + 1]
        rest = rest[:j] + rest[j + 2:]
    results = {}
    for name, extra in (("ce", ["--kl", "0"]), ("kl", ["--kl", kl])):
        path = f"{out[:-len('.safetensors')] if out.endswith('.safetensors') else out}.{name}.safetensors"
        cmd = ["/usr/bin/python3", os.path.join(_HERE, "train.py")] + rest + extra + ["--out", path]
        print("$ " + " ".join(cmd), flush=True)
        if subprocess.run(cmd).returncode != 0:
            print(f"make_model: the {name} run failed", file=sys.stderr)
            return 1
        with open(path + ".training.json") as f:
            v = json.load(f)["training.metrics"]["validation"]
        results[name] = (path, v, (v["type_accuracy"] + v["attention_accuracy"]) / 2)
    for name, (path, v, score) in results.items():
        print(f"{name}: validation type {v['type_accuracy']:.4f}, attention {v['attention_accuracy']:.4f}, "
              f"score {score:.4f}  ({path})")
    best = max(results, key=lambda n: results[n][2])
    shutil.copyfile(results[best][0], out)
    shutil.copyfile(results[best][0] + ".training.json", out + ".training.json")
    print(f"make_model: kept the {best} recipe -> {out}")
    print(f"evaluate: h2rat_eval {rest[0] if rest else 'DIR'} --model {out} --plot pr.png --figure figure.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
