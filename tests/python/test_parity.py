"""The module answers as h2rat_infer --json does, on the committed simulator frames (same keys, probabilities
and attention within 1e-5), whatever the way the frame is given (image, EncodedFrame, strided view, Monitor)."""
import ast
import json
import os
import re
import subprocess
import sys
import threading
import time

import cv2
import numpy as np
import pytest

from conftest import FRAMES, ROOT, THREADS, infer_batch, infer_json, regression_cases, run_infer

TOLERANCE = 1e-5
README_FRAME = FRAMES / "K-P1-0000001001.png"
README_REMINDER = "your fingers won't close around that cup"
BATCH_ONLY_KEYS = {"line", "truncated"}  # h2rat_infer --batch adds these to the --json object
TIMING_KEYS = {"timing_ms"}


def assert_same_answer(py, cli, tolerance=TOLERANCE):
    assert set(py) == set(cli) - BATCH_ONLY_KEYS
    assert py["type"] == cli["type"]
    assert set(py["probabilities"]) == set(cli["probabilities"])
    for name, p in cli["probabilities"].items():
        assert py["probabilities"][name] == pytest.approx(p, abs=tolerance), name
    for key in ("attention", "attention_layer1"):
        assert isinstance(py[key], np.ndarray) and py[key].dtype == np.float32 and py[key].shape == (196,)
        np.testing.assert_allclose(py[key], np.asarray(cli[key], dtype=np.float64), rtol=0, atol=tolerance)
    assert len(py["focus"]) == len(cli["focus"])
    for a, b in zip(py["focus"], cli["focus"]):
        assert (a["row"], a["col"], a["box"]) == (b["row"], b["col"], b["box"])
        assert a["weight"] == pytest.approx(b["weight"], abs=tolerance)
    for key in ("correction", "tokens", "unknown_words", "backend", "precision", "algorithm", "isa"):
        assert py[key] == cli[key], key
    assert set(py["timing_ms"]) == set(cli["timing_ms"]) == {"encode", "assess"}


def test_readme_example_equals_h2rat_infer_json(h2rat, engine):
    """The README's line, checked against `h2rat_infer --json` on the same frame."""
    py = engine.assess(cv2.imread(str(README_FRAME)), README_REMINDER)
    cli = infer_json(README_FRAME, README_REMINDER)
    assert_same_answer(py, cli)
    assert py["type"] in h2rat.TYPES
    assert sum(py["probabilities"].values()) == pytest.approx(1.0, abs=1e-5)
    assert py["timing_ms"]["encode"] > 0


def readme_python_line():
    """The Python code of the README's `PYTHONPATH=build/apps/h2rat_python /usr/bin/python3 -c "..."` line."""
    for line in (ROOT / "README.md").read_text().splitlines():
        m = re.match(r'\s*PYTHONPATH=build/apps/h2rat_python /usr/bin/python3 -c "(.*)"\s*$', line)
        if m:
            return m.group(1)
    raise AssertionError("no `PYTHONPATH=build/apps/h2rat_python /usr/bin/python3 -c` line in README.md")


def test_readme_line_runs_and_equals_h2rat_infer_json():
    """The README's line itself, run as written (from the source tree, the module ctest built on PYTHONPATH)."""
    code = readme_python_line()
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=600,
                         env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    probabilities = ast.literal_eval(re.search(r"'probabilities': (\{[^}]*\})", out.stdout).group(1))
    frame = re.search(r"cv2.imread\('([^']+)'\)", code).group(1)
    reminder = re.search(r"\), '([^']+)'\)\)$", code).group(1)
    cli = infer_json(ROOT / frame, reminder)
    assert set(probabilities) == set(cli["probabilities"])
    for name, p in cli["probabilities"].items():
        assert probabilities[name] == pytest.approx(p, abs=TOLERANCE), name


def test_every_committed_frame_equals_h2rat_infer(engine):
    cases = regression_cases()
    assert len(cases) == len(list(FRAMES.glob("*.png"))) >= 8
    answers = infer_batch(cases)
    assert all("error" not in a for a in answers), answers
    types = set()
    for (frame, reminder), cli in zip(cases, answers):
        py = engine.assess(cv2.imread(str(frame)), reminder)
        assert_same_answer(py, cli)
        types.add(py["type"])
    assert len(types) >= 2, "every frame got the same type: the comparison would not notice a constant answer"


def test_encoded_frame_answers_many_reminders(h2rat, engine):
    image = cv2.imread(str(README_FRAME))
    frame = engine.encode(image)
    assert isinstance(frame, h2rat.EncodedFrame)
    assert (frame.width, frame.height) == (image.shape[1], image.shape[0]) and frame.encode_ms > 0
    reminders = [README_REMINDER, "you are going to knock the cup over", "wrong cup, take the red one"]
    cli = infer_batch([(README_FRAME, r) for r in reminders])
    for reminder, expected in zip(reminders, cli):
        answer = engine.assess(frame, reminder)
        assert_same_answer(answer, expected)
        assert answer["timing_ms"]["encode"] == 0  # no trunk for a frame already encoded


def test_image_layouts_give_the_same_answer(engine):
    """A strided view (RGB decoded, reversed to BGR), a grey image as H x W and as H x W x 1, and BGRA."""
    bgr = cv2.imread(str(README_FRAME))
    reference = engine.assess(bgr, README_REMINDER)
    view = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)[:, :, ::-1]
    assert not view.flags["C_CONTIGUOUS"]
    same = engine.assess(view, README_REMINDER)
    np.testing.assert_array_equal(same["attention"], reference["attention"])
    assert same["probabilities"] == reference["probabilities"]
    bgra = engine.assess(cv2.cvtColor(bgr, cv2.COLOR_BGR2BGRA), README_REMINDER)
    np.testing.assert_allclose(bgra["attention"], reference["attention"], atol=TOLERANCE, rtol=0)

    grey_path = ROOT / "tests" / "vision" / "images" / "gripper_grey.png"
    grey = cv2.imread(str(grey_path), cv2.IMREAD_UNCHANGED)
    assert grey.ndim == 2
    flat = engine.assess(grey, README_REMINDER)
    assert_same_answer(flat, infer_json(grey_path, README_REMINDER))
    column = engine.assess(grey[:, :, None], README_REMINDER)
    assert column["probabilities"] == flat["probabilities"]


def test_bytes_reminder_and_border(engine):
    image = cv2.imread(str(README_FRAME))
    as_str = engine.assess(image, README_REMINDER)
    assert engine.assess(image, README_REMINDER.encode())["probabilities"] == as_str["probabilities"]
    for border in (0, 3):
        cli = json.loads(run_infer("--image", str(README_FRAME), "--reminder", README_REMINDER, "--json",
                                   "--border", str(border)))
        assert_same_answer(engine.assess(image, README_REMINDER, border=border), cli)


def test_monitor_answers_on_the_pushed_frame(h2rat, engine):
    image = cv2.imread(str(README_FRAME))
    monitor = h2rat.Monitor(threads=THREADS)
    with pytest.raises(h2rat.Error, match="no frame has been encoded yet"):
        monitor.assess(README_REMINDER)
    monitor.push_frame(image, 12.5)
    assert monitor.wait_for_encoded(1, timeout=300)
    answer = monitor.assess(README_REMINDER)
    assert answer["frame"]["sequence"] == 1 and answer["frame"]["timestamp"] == 12.5
    assert answer["frame"]["age_ms"] >= 0
    expected = engine.assess(image, README_REMINDER)
    del answer["frame"]
    assert_same_answer(answer, expected)
    stats = monitor.stats
    assert stats["pushed"] == 1 and stats["encoded"] == 1 and stats["failed"] == 0
    assert monitor.info["backend"] == engine.info["backend"]


def test_gil_released_while_encoding(engine):
    """While one thread encodes, another keeps running Python code: were the GIL held for the whole encode,
    this loop (each turn gives the GIL away and takes it back) would get through about one turn; released, it
    gets through thousands in the milliseconds a VGG16 encode takes even on the fastest machine."""
    image = cv2.imread(str(README_FRAME))
    worker = threading.Thread(target=engine.encode, args=(image,))
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0)
    worker.join()
    assert ticks >= 50, f"only {ticks} turns of the other thread ran while the frame was encoded"


def test_concurrent_callers_get_the_right_answers(engine):
    image = cv2.imread(str(README_FRAME))
    expected = engine.assess(image, README_REMINDER)
    results, errors = [], []

    def call():
        try:
            results.append(engine.assess(image, README_REMINDER))
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)
    threads = [threading.Thread(target=call) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(results) == 3
    for r in results:
        assert r["probabilities"] == expected["probabilities"]


def test_region_entity_labels_give_a_correction(engine, h2rat):
    """Entity labels per region (what covers each region) let the engine name the attended thing and choose a
    correction, through assess(image), encode(image) and the Monitor alike."""
    image = cv2.imread(str(README_FRAME))
    assert engine.assess(image, README_REMINDER)["correction"] is None  # no labels: no correction
    assert "hand" in engine.entities and engine.corrections
    hand = engine.entities.index("hand")
    everywhere = [hand] * 196
    answer = engine.assess(image, README_REMINDER, region_entity=everywhere)
    assert answer["correction"] in engine.corrections
    focus = answer["focus"][0]
    only_focus = [-1] * 196
    only_focus[focus["row"] * 14 + focus["col"]] = hand
    assert engine.assess(image, README_REMINDER, region_entity=np.array(only_focus))["correction"] == answer["correction"]
    frame = engine.encode(image, region_entity=everywhere)
    assert engine.assess(frame, README_REMINDER)["correction"] == answer["correction"]
    monitor = h2rat.Monitor(threads=THREADS)
    monitor.push_frame(image, 0.0, region_entity=everywhere)
    assert monitor.wait_for_encoded(1, timeout=300)
    assert monitor.assess(README_REMINDER)["correction"] == answer["correction"]
