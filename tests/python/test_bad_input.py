"""Bad input raises h2rat.Error with the engine's message (and .code); nothing crashes the interpreter, and
the engine keeps answering afterwards."""
import cv2
import numpy as np
import pytest

from conftest import FRAMES, ROOT, THREADS

FRAME = FRAMES / "K-P1-0000001001.png"
REMINDER = "your fingers won't close around that cup"


def check_code(info, code):
    assert info.value.code == code, f"code {info.value.code}, expected {code}: {info.value}"


# ---- the model and the trunk --------------------------------------------------------------------------
def test_missing_model_file(h2rat):
    with pytest.raises(h2rat.Error, match="does not exist") as info:
        h2rat.Engine(model="/nonexistent/h2rat.safetensors")
    check_code(info, "not_found")
    assert "/nonexistent/h2rat.safetensors" in str(info.value)


def test_invalid_model_file(h2rat, tmp_path):
    bad = tmp_path / "garbage.safetensors"
    bad.write_bytes(b"\x10\x00\x00\x00\x00\x00\x00\x00{not json at all}")
    with pytest.raises(h2rat.Error, match="cannot load the model") as info:
        h2rat.Engine(model=bad)  # a pathlib.Path is accepted
    check_code(info, "bad_model_file")
    empty = tmp_path / "empty.safetensors"
    empty.write_bytes(b"")
    with pytest.raises(h2rat.Error) as info:
        h2rat.Monitor(model=str(empty))
    check_code(info, "bad_model_file")


def test_default_model_search_follows_h2rat_model(h2rat, monkeypatch):
    monkeypatch.setenv("H2RAT_MODEL", "/nonexistent/pinned.safetensors")
    with pytest.raises(h2rat.Error, match="no model at /nonexistent/pinned.safetensors") as info:
        h2rat.Engine()
    check_code(info, "not_found")


def test_missing_trunk(h2rat):
    with pytest.raises(h2rat.Error, match="cannot open the trunk") as info:
        h2rat.Engine(trunk="/nonexistent/vgg16-trunk.onnx")
    check_code(info, "bad_trunk")


def test_trunk_the_model_was_not_trained_on(h2rat):
    other = ROOT / "tests" / "core" / "fixtures" / "reference_model.safetensors"
    with pytest.raises(h2rat.Error) as info:
        h2rat.Engine(model=other, threads=THREADS)
    check_code(info, "trunk_mismatch")


@pytest.mark.parametrize("kwargs, match", [
    ({"backend": "cuda"}, "unknown backend 'cuda'"),
    ({"precision": "fp8"}, "unknown precision 'fp8'"),
    ({"algorithm": "fft"}, "unknown algorithm 'fft'"),
    ({"threads": -1}, "threads must be >= 0"),
    ({"border": 9}, r"border 9 is outside \[-1, 6\]"),
])
def test_bad_options(h2rat, kwargs, match):
    with pytest.raises(h2rat.Error, match=match) as info:
        h2rat.Engine(**kwargs)
    check_code(info, "invalid_argument")


# ---- reminders and images -----------------------------------------------------------------------------
@pytest.mark.parametrize("reminder", ["", "   ", "?!", b""])
def test_reminder_without_words(h2rat, engine, reminder):
    image = cv2.imread(str(FRAME))
    with pytest.raises(h2rat.Error, match="the reminder has no words") as info:
        engine.assess(image, reminder)
    check_code(info, "invalid_argument")
    with pytest.raises(h2rat.Error, match="no words"):
        engine.assess(engine.encode(image), reminder)


def test_reminder_not_text(engine):
    with pytest.raises(TypeError):
        engine.assess(cv2.imread(str(FRAME)), None)


@pytest.mark.parametrize("image, match", [
    (np.zeros((0, 0, 3), np.uint8), r"image is empty \(shape \(0, 0, 3\)\)"),
    (np.zeros((448, 0, 3), np.uint8), "image is empty"),
    (np.zeros((0, 448), np.uint8), "image is empty"),
    (np.zeros((448, 448, 3), np.float32), "image must be uint8 .*not float32"),
    (np.zeros((448, 448, 3), np.uint16), "image must be uint8 .*not uint16"),
    (np.zeros((448, 448, 3), np.int8), "image must be uint8"),
    (np.zeros((448, 448, 3), bool), "image must be uint8"),
    (np.zeros((448, 448, 2), np.uint8), r"1 \(grey\), 3 \(BGR\) or 4 \(BGRA\) channels, not 2"),
    (np.zeros((448, 448, 5), np.uint8), "channels, not 5"),
    (np.zeros((448 * 448 * 3,), np.uint8), r"shape \(H, W\) or \(H, W, C\), not \(602112,\)"),
    (np.zeros((2, 448, 448, 3), np.uint8), r"not \(2, 448, 448, 3\)"),
    ([[0, 0, 0]], "must be a NumPy uint8 array .* not list"),
    (None, "not NoneType"),
    ("frame.png", "not str"),
])
def test_bad_images(h2rat, engine, image, match):
    for call in (lambda: engine.assess(image, REMINDER), lambda: engine.encode(image)):
        with pytest.raises(h2rat.Error, match=match) as info:
            call()
        check_code(info, "bad_image")


def test_frame_of_another_engine(h2rat, engine):
    other = h2rat.Engine(threads=THREADS)  # same file, another Model
    frame = other.encode(cv2.imread(str(FRAME)))
    with pytest.raises(h2rat.Error, match="encoded by another Engine") as info:
        engine.assess(frame, REMINDER)
    check_code(info, "invalid_argument")
    assert other.assess(frame, REMINDER)["type"]


def test_monitor_bad_input(h2rat):
    monitor = h2rat.Monitor(threads=THREADS)
    with pytest.raises(h2rat.Error, match="no frame has been encoded yet"):
        monitor.assess(REMINDER)
    with pytest.raises(h2rat.Error, match="image must be uint8"):
        monitor.push_frame(np.zeros((10, 10, 3), np.float64), 0.0)
    with pytest.raises(h2rat.Error, match="image is empty"):
        monitor.push_frame(np.zeros((0, 10, 3), np.uint8), 0.0)
    assert monitor.stats["pushed"] == 0  # refused before the Monitor saw them
    monitor.push_frame(cv2.imread(str(FRAME)), 1.0)
    assert monitor.wait_for_encoded(1, timeout=300)
    with pytest.raises(h2rat.Error, match="no words"):
        monitor.assess("  ")
    assert monitor.assess(REMINDER)["frame"]["sequence"] == 1


def test_engine_still_answers_after_errors(h2rat, engine):
    for bad in (np.zeros((0, 0, 3), np.uint8), np.zeros((4, 4), np.float32)):
        with pytest.raises(h2rat.Error):
            engine.assess(bad, REMINDER)
    with pytest.raises(h2rat.Error):
        engine.assess(cv2.imread(str(FRAME)), "")
    answer = engine.assess(cv2.imread(str(FRAME)), REMINDER)
    assert answer["type"] in h2rat.TYPES


def test_error_is_a_runtime_error_with_docstrings(h2rat):
    assert issubclass(h2rat.Error, RuntimeError)
    for thing in (h2rat, h2rat.Engine, h2rat.Engine.assess, h2rat.Engine.encode, h2rat.Monitor,
                  h2rat.Monitor.push_frame, h2rat.Monitor.assess, h2rat.EncodedFrame):
        assert thing.__doc__ and len(thing.__doc__) > 40, thing


@pytest.mark.parametrize("labels, match", [
    ([0] * 195, "region_entity must have 196 entries .* not 195"),
    ([0] * 195 + [999], r"region_entity\[195\] = 999 is not -1 or an entity of the model"),
    ([-2] + [0] * 195, r"region_entity\[0\] = -2"),
    (["hand"] * 196, "region_entity must be a sequence of 196 ints"),
    (7, "region_entity must be a sequence of 196 ints"),
])
def test_bad_region_entity(h2rat, engine, labels, match):
    image = cv2.imread(str(FRAME))
    for call in (lambda: engine.assess(image, REMINDER, region_entity=labels),
                 lambda: engine.encode(image, region_entity=labels)):
        with pytest.raises(h2rat.Error, match=match) as info:
            call()
        check_code(info, "invalid_argument")


def test_region_entity_with_an_encoded_frame(h2rat, engine):
    frame = engine.encode(cv2.imread(str(FRAME)))
    with pytest.raises(h2rat.Error, match="give it to encode"):
        engine.assess(frame, REMINDER, region_entity=[-1] * 196)
