#!/usr/bin/python3
"""Embeds a correction table in a copy of an h2rat model file (docs/avoidance.md, docs/model-format.md).

    /usr/bin/python3 tools/train/correction_table.py MODEL.safetensors TABLE.json --out MODEL2.safetensors

TABLE.json is what `h2rat_sim correction-table` writes: {"entities", "corrections", "probabilities", ...};
only those three fields go into the model's `h2rat.correction_table` metadata (the counts and the source stay
in the JSON). The tensors are copied unchanged (same dtype), every other metadata key is kept; an existing
table is replaced. The output must differ from the input unless --in-place is given.

    /usr/bin/python3 tools/train/correction_table.py --resmooth TABLE.json --alpha A --table-out TABLE2.json

recomputes the probabilities from the table's counts with pseudo-count alpha per cell (the rule of
`h2rat_sim correction-table --alpha`, see resmooth()) without simulating again; --alpha with a model
re-smooths before embedding.
"""
from __future__ import annotations

import argparse
import json
import os
import struct
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from h2rat_py import model as h2m  # noqa: E402


def tensor_dtype(path: str) -> str:
    """The dtype of the file's tensors (F32 or F16); BF16 files are written back as F32."""
    with open(path, "rb") as f:
        (n,) = struct.unpack("<Q", f.read(8))
        header = json.loads(f.read(n).decode("utf-8"))
    dtypes = {v["dtype"] for k, v in header.items() if k != "__metadata__"}
    if dtypes <= {"F16"}:
        return "F16"
    return "F32"


def load_table(path: str) -> dict:
    with open(path, encoding="utf-8") as f:
        full = json.load(f)
    missing = [k for k in ("entities", "corrections", "probabilities") if k not in full]
    if missing:
        raise ValueError(f"{path}: not a correction table (missing {', '.join(missing)})")
    table = {k: full[k] for k in ("entities", "corrections", "probabilities")}
    h2m.check_correction_table(table)
    return table


def resmooth(full: dict, alpha: float) -> dict:
    """The smoothing of apps/h2rat_sim/correction_table_command.cpp, from full["counts"][type][entity][c]: each
    (type, entity) row gets alpha * C pseudo-counts spread as the type's Laplace-smoothed correction
    frequencies, so an unseen row backs off to what the type usually needs."""
    if not alpha > 0:
        raise ValueError("--alpha must be positive")
    counts = full.get("counts")
    if counts is None:
        raise ValueError("the table has no counts to re-smooth")
    C = len(full["corrections"])
    probabilities = []
    for rows in counts:
        prior = [alpha + sum(row[c] for row in rows) for c in range(C)]
        prior_sum = alpha * C + sum(sum(row) for row in rows)
        mass = alpha * C
        probabilities.append([[(row[c] + mass * prior[c] / prior_sum) / (sum(row) + mass) for c in range(C)]
                              for row in rows])
    out = dict(full)
    out["probabilities"] = probabilities
    source = dict(full.get("source", {}))
    source["resmoothed"] = f"tools/train/correction_table.py --resmooth --alpha {alpha}"
    out["source"] = source
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", nargs="?", help="model file (h2rat safetensors)")
    ap.add_argument("table", nargs="?", help="correction table JSON (h2rat_sim correction-table --out)")
    ap.add_argument("--out", help="the copy with the table embedded")
    ap.add_argument("--in-place", action="store_true", help="allow --out to be the input model")
    ap.add_argument("--alpha", type=float, help="re-smooth the probabilities from the table's counts first")
    ap.add_argument("--resmooth", metavar="TABLE", help="only re-smooth TABLE (with --alpha, --table-out)")
    ap.add_argument("--table-out", help="where --resmooth writes the table")
    a = ap.parse_args(argv)
    if a.resmooth:
        if a.alpha is None or not a.table_out:
            print("correction_table.py: --resmooth needs --alpha and --table-out", file=sys.stderr)
            return 2
        try:
            with open(a.resmooth, encoding="utf-8") as f:
                full = resmooth(json.load(f), a.alpha)
            h2m.check_correction_table({k: full[k] for k in ("entities", "corrections", "probabilities")})
        except (OSError, ValueError, KeyError, json.JSONDecodeError) as e:
            print(f"correction_table.py: {e}", file=sys.stderr)
            return 1
        with open(a.table_out, "w", encoding="utf-8") as f:
            json.dump(full, f, indent=1)
            f.write("\n")
        print(json.dumps({"table_out": a.table_out, "alpha": a.alpha}))
        return 0
    if not a.model or not a.table or not a.out:
        print("correction_table.py: give MODEL TABLE --out MODEL2 (or --resmooth)", file=sys.stderr)
        return 2
    if os.path.abspath(a.out) == os.path.abspath(a.model) and not a.in_place:
        print("correction_table.py: --out is the input model; pass --in-place to overwrite it", file=sys.stderr)
        return 2
    try:
        if a.alpha is not None:
            with open(a.table, encoding="utf-8") as f:
                full = resmooth(json.load(f), a.alpha)
            table = {k: full[k] for k in ("entities", "corrections", "probabilities")}
            h2m.check_correction_table(table)
        else:
            table = load_table(a.table)
        tensors, metadata = h2m.read_safetensors(a.model)
        if "h2rat.format_version" not in metadata:
            raise ValueError(f"{a.model}: not an h2rat model (no h2rat.format_version)")
        dtype = tensor_dtype(a.model)
    except (OSError, ValueError, KeyError, json.JSONDecodeError, struct.error) as e:
        print(f"correction_table.py: {e}", file=sys.stderr)
        return 1
    metadata = dict(metadata)
    metadata["h2rat.correction_table"] = json.dumps(table, separators=(",", ":"))
    out_dir = os.path.dirname(os.path.abspath(a.out))
    fd, tmp = tempfile.mkstemp(prefix=".correction-table-", dir=out_dir)
    os.close(fd)
    try:
        h2m.write_safetensors(tmp, tensors, metadata, dtype)
        # Read it back through the trainer's loader: the copy must still be a complete, valid model.
        _, info = h2m.load_model(tmp)
        if info["correction_table"] != table:
            raise ValueError("the table read back differs from the one written")
        os.replace(tmp, a.out)
    except Exception as e:  # noqa: BLE001 - report any failure and leave nothing half-written
        os.unlink(tmp)
        print(f"correction_table.py: {e}", file=sys.stderr)
        return 1
    print(json.dumps({"out": a.out, "entities": len(table["entities"]), "corrections": len(table["corrections"]),
                      "dtype": dtype}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
