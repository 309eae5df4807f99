#!/usr/bin/env python3
"""ctest eval_fresh_frames: `h2rat_eval --reminders` without a dataset renders fresh frames with the simulator
and reuses them on the next run only while the simulator build is the same (its bytes' fingerprint is stamped
in the directory): a rebuilt simulator gets its default directory rendered anew, and a directory the user
named that holds another build's frames is refused (exit 2), never scored silently.

    test_fresh_frames.py H2RAT_EVAL    (run from the source root; needs the trunk and the shipped model)
"""
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    evaluator = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="h2rat-fresh-") as tmp:
        sim = os.path.join(tmp, "h2rat_sim")
        with open(os.path.join(HERE, "fake_simulator.py")) as f:
            source = f.read()
        with open(sim, "w") as f:  # the copy must find tests/model/frames beside the original
            f.write(source.replace('HERE = os.path.dirname(os.path.abspath(__file__))', f'HERE = {HERE!r}'))
        os.chmod(sim, 0o755)
        reminders = os.path.join(tmp, "reminders.tsv")
        with open(reminders, "w") as f:
            f.write("case\treminder\nK-P1\tturn your hand, the fingers won't close\nF-R2\tnothing there, wrong spot\n")

        def evaluate(fresh_dir=None, env=None):
            cmd = [evaluator, "--reminders", reminders, "--model", "models/h2rat-jaco.safetensors",
                   "--simulator", sim, "--fresh-per-case", "1"]
            if fresh_dir:
                cmd += ["--fresh-dir", fresh_dir]
            return subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)

        def rebuild_simulator(tag):
            with open(sim, "a") as f:
                f.write(f"# rebuilt: {tag}\n")

        named = os.path.join(tmp, "named")
        r = evaluate(named)
        assert r.returncode == 0, r.stderr[-2000:]
        assert os.path.isfile(os.path.join(named, "simulator.fingerprint")), "no fingerprint stamped"
        marker = os.path.join(named, "frames", "marker")
        open(marker, "w").close()
        r = evaluate(named)  # same build: reused
        assert r.returncode == 0 and os.path.exists(marker), (r.returncode, r.stderr[-2000:])
        rebuild_simulator("one")
        r = evaluate(named)  # another build, named directory: refused
        assert r.returncode == 2 and "another simulator build" in r.stderr, (r.returncode, r.stderr[-2000:])
        assert os.path.exists(marker), "a named directory must not be deleted"

        env = dict(os.environ, TMPDIR=os.path.join(tmp, "tmpdir"))
        os.makedirs(env["TMPDIR"])
        r = evaluate(env=env)
        assert r.returncode == 0, r.stderr[-2000:]
        (default,) = [os.path.join(env["TMPDIR"], d) for d in os.listdir(env["TMPDIR"])]
        marker = os.path.join(default, "frames", "marker")
        open(marker, "w").close()
        rebuild_simulator("two")
        r = evaluate(env=env)  # another build, default directory: rendered anew
        assert r.returncode == 0 and "rendering it anew" in r.stderr, (r.returncode, r.stderr[-2000:])
        assert not os.path.exists(marker), "the default directory was not rendered anew"
    print("eval_fresh_frames: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
