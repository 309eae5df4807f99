#!/usr/bin/env python3
"""ctest sim_avoid_intent_cli: `h2rat_sim avoid --intent-episodes` end to end without a model (the baselines,
the truth stand-in), its JSON reporting intent episodes apart, its bad arguments (exit 2), and the reminders
it takes for them:
`tools/reminders/intent.py --dir` writes one per truth file, naming the intended candidate, the same whatever
other files lie beside it (shards of a run agree).

    test_avoid_intent_cli.py H2RAT_SIM    (run from the source root)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join("tools", "reminders"))
import intent  # noqa: E402

INTENT = ("K-I1", "K-I2", "F-I1", "F-I2")
PY = "/usr/bin/python3"


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)


def check_avoid(sim, tmp):
    cache = os.path.join(tmp, "outcomes.jsonl")
    r = run([sim, "avoid", "--intent-episodes", "4", "--seed", "1000", "--baselines-only", "--json", "--cache", cache])
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["episodes"] == 0, out  # the standard episodes' keys stay theirs
    j = out["intent"]
    assert j["episodes"] == 4 and j["skipped"] == 0, j
    assert sorted(j["per_case"]) == sorted(INTENT), j["per_case"]
    # Seed 1001 of each case: left alone it fails, the intended candidate succeeds (tests/sim/test_avoid_intent_slow).
    assert j["baselines"]["none"] == 0.0 and j["baselines"]["oracle"] == 1.0, j["baselines"]
    # The truth stand-in attends the intended candidate's own map: it lands there, as the oracle does (the
    # outcomes come from the cache the first run wrote).
    r = run([sim, "avoid", "--intent-episodes", "4", "--seed", "1000", "--stand-in", "truth", "--table",
             "models/correction-table.json", "--json", "--cache", cache])
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads(r.stdout)["intent"]["avoidance_rate"] == 1.0, r.stdout
    for bad in (["--episodes", "0"], ["--intent-episodes", "-1"], ["--intent-episodes", "100001"]):
        r = run([sim, "avoid", "--baselines-only"] + bad)
        assert r.returncode == 2, (bad, r.returncode, r.stderr)


def check_reminders(sim, tmp):
    truths = os.path.join(tmp, "truths")
    os.makedirs(truths)
    for case in INTENT:
        for seed in (1001, 1003):
            name = f"{case}-{seed}"
            r = run([sim, "render", "--case", case, "--seed", str(seed), "--out", os.path.join(tmp, name + ".png"),
                     "--truth", os.path.join(truths, name + ".json")])
            assert r.returncode == 0, r.stderr[-2000:]

    def reminders(directory):
        tsv = os.path.join(tmp, "r.tsv")
        r = run([PY, "tools/reminders/intent.py", "--dir", directory, "--seed", "9", "--out", tsv])
        assert r.returncode == 0, r.stderr
        return dict(line.rstrip("\n").split("\t", 1) for line in open(tsv, encoding="utf-8"))

    everything = reminders(truths)
    assert len(everything) == 8, everything
    named = 0
    for name, text in everything.items():
        t = json.load(open(os.path.join(truths, name + ".json")))
        named += intent.names_candidate(text, t["candidates"][t["intended"]], t["candidates"])
    assert named >= 6, (named, everything)  # a few vague ones ("not that one") are allowed
    half = os.path.join(tmp, "half")
    os.makedirs(half)
    for name in list(everything)[::2]:
        shutil.copy(os.path.join(truths, name + ".json"), half)
    assert reminders(half) == {k: everything[k] for k in list(everything)[::2]}
    r = run([PY, "tools/reminders/intent.py", "--dir", truths])  # no --out
    assert r.returncode == 2, r.returncode


def main():
    sim = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="h2rat-avoid-intent-") as tmp:
        check_avoid(sim, tmp)
        check_reminders(sim, tmp)
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
