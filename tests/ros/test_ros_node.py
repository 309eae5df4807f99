"""h2rat_ros on a real ROS 1 graph, on loopback only: Debian's `rosmaster --core` on a free 127.0.0.1 port, the
node, and this process as a rospy node publishing committed simulator frames and reminders. Checks the answers
against h2rat_infer --json on the same frames, that malformed images (wrong encoding, zero size, step
mismatch) are logged as ROS errors while the node keeps answering, and that no process is left behind.

Run by ctest with Debian's /usr/bin/python3 (tests/ros/CMakeLists.txt sets H2RAT_ROS, H2RAT_INFER).
"""
import json
import os
import pathlib
import queue
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xmlrpc.client

import cv2
import pytest

ROOT = pathlib.Path(os.environ.get("H2RAT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
NODE = os.environ["H2RAT_ROS"]
INFER = os.environ["H2RAT_INFER"]
FRAME = ROOT / "tests" / "model" / "frames" / "K-P1-0000001001.png"
GREY = ROOT / "tests" / "vision" / "images" / "gripper_grey.png"
REMINDER = "your fingers won't close around that cup"
TOLERANCE = 1e-5
TIMEOUT = 300  # seconds for one answer: the node's first encode on a busy machine


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def processes_with(marker):
    """Pids (other than ours) whose environment holds `marker`: what this test started and did not stop."""
    found = []
    for entry in pathlib.Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            if marker.encode() in (entry / "environ").read_bytes():
                found.append(int(entry.name))
        except OSError:
            pass
    return found


class Graph:
    """rosmaster + h2rat_ros, each in its own process group; stop() ends them and checks none is left."""

    def __init__(self, tmp):
        self.tmp = pathlib.Path(tmp)
        self.children = []
        for _attempt in range(5):  # a port taken between free_port() and rosmaster's bind: try another
            self.port = free_port()
            self.uri = f"http://127.0.0.1:{self.port}/"
            os.environ.update({"ROS_MASTER_URI": self.uri, "ROS_IP": "127.0.0.1", "ROS_HOME": str(self.tmp),
                               "ROS_LOG_DIR": str(self.tmp / "log")})
            os.environ.pop("ROS_HOSTNAME", None)
            master = self.start("rosmaster", ["rosmaster", "--core", "-p", str(self.port)])
            if self.wait_for_master(master):
                return
            self.stop_one(master)
        raise RuntimeError("rosmaster did not start on a free loopback port: " + self.log("rosmaster"))

    def start(self, name, argv):
        out = open(self.tmp / f"{name}.log", "wb")
        # setpriv --pdeathsig: the child is killed when this test process dies, however it dies (ctest's
        # timeout too); its own process group lets stop() end whatever it started.
        p = subprocess.Popen(["setpriv", "--pdeathsig", "KILL", "--", *argv], stdout=out, stderr=subprocess.STDOUT,
                             stdin=subprocess.DEVNULL, env=dict(os.environ), start_new_session=True)
        p.name = name
        self.children.append(p)
        return p

    def log(self, name):
        path = self.tmp / f"{name}.log"
        return path.read_text(errors="replace") if path.exists() else ""

    def wait_for_master(self, master, seconds=60):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and master.poll() is None:
            try:
                code, _msg, _pid = xmlrpc.client.ServerProxy(self.uri).getPid("/h2rat_test")
                if code == 1:
                    return True
            except OSError:
                pass
            time.sleep(0.2)
        return False

    def stop_one(self, p, seconds=15):
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGINT)  # roscpp and rosmaster shut down cleanly on SIGINT
                p.wait(seconds)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                pass
        try:
            os.killpg(p.pid, signal.SIGKILL)  # the group: anything it started goes too
        except ProcessLookupError:
            pass
        p.wait(seconds)

    def stop(self):
        for p in reversed(self.children):  # the node before the master
            self.stop_one(p)
        deadline = time.monotonic() + 10
        while processes_with(self.uri) and time.monotonic() < deadline:
            time.sleep(0.2)
        return processes_with(self.uri)


@pytest.fixture(scope="module")
def graph():
    import rospy
    with tempfile.TemporaryDirectory(prefix="h2rat_ros_test.") as tmp:
        g = Graph(tmp)
        try:
            g.node = g.start("h2rat_ros", [NODE, "_threads:=2", "_frame_timeout:=300"])
            rospy.init_node("h2rat_test", anonymous=True, disable_signals=True)
            yield g
        finally:
            rospy.signal_shutdown("test over")
            left = g.stop()
            print("h2rat_ros log:\n" + g.log("h2rat_ros"), file=sys.stderr)
        assert not left, f"processes left behind: {left}"


class Client:
    """This process's side: publishers of frames and reminders, the subscriber of /h2rat/assessment."""

    def __init__(self, graph):
        import rospy
        from sensor_msgs.msg import Image
        from std_msgs.msg import String
        self.rospy, self.Image, self.String, self.graph = rospy, Image, String, graph
        self.answers = queue.Queue()
        self.sub = rospy.Subscriber("/h2rat/assessment", String, lambda m: self.answers.put(json.loads(m.data)))
        self.overlays = queue.Queue()
        self.overlay_sub = rospy.Subscriber("/h2rat/overlay", Image, self.overlays.put)
        self.image_pub = rospy.Publisher("/camera/image_raw", Image, queue_size=10)
        self.reminder_pub = rospy.Publisher("/h2rat/reminder", String, queue_size=10)
        self.count = 0  # frames made: each gets its own stamp, 1000 + count seconds
        deadline = time.monotonic() + TIMEOUT
        while not (self.image_pub.get_num_connections() and self.reminder_pub.get_num_connections() and
                   self.sub.get_num_connections() and self.overlay_sub.get_num_connections()):
            assert graph.node.poll() is None, "h2rat_ros exited:\n" + graph.log("h2rat_ros")
            assert time.monotonic() < deadline, "h2rat_ros did not connect:\n" + graph.log("h2rat_ros")
            time.sleep(0.2)

    def image(self, pixels, encoding, **override):
        msg = self.Image()
        self.count += 1
        msg.header.stamp = self.rospy.Time(1000 + self.count, 250)
        msg.header.frame_id = "camera"
        msg.height, msg.width = pixels.shape[:2]
        msg.encoding = encoding
        msg.step = msg.width * (pixels.shape[2] if pixels.ndim == 3 else 1)
        msg.data = pixels.tobytes()
        for k, v in override.items():
            setattr(msg, k, v)
        return msg

    def publish_frame(self, msg):
        """Publishes; returns the frame's stamp seconds, which name it (rospy writes its own header.seq, which
        publish() leaves in msg)."""
        self.image_pub.publish(msg)
        return msg.header.stamp.secs

    def ask(self, reminder, frame_secs):
        """Publishes the reminder until it is answered on the frame stamped `frame_secs` (the frame may still be
        travelling or in the trunk: answers before are on the previous frame or say no_frame); returns it."""
        deadline = time.monotonic() + TIMEOUT
        while time.monotonic() < deadline:
            assert self.graph.node.poll() is None, "h2rat_ros exited:\n" + self.graph.log("h2rat_ros")
            self.reminder_pub.publish(self.String(reminder))
            try:
                answer = self.answers.get(timeout=5)
            except queue.Empty:
                continue
            if answer.get("frame", {}).get("stamp", {}).get("secs") == frame_secs:
                return answer
            time.sleep(0.5)
        raise AssertionError(f"no answer on frame {frame_secs} within {TIMEOUT} s:\n" + self.graph.log("h2rat_ros"))

    def next_answer(self, seconds=60):
        return self.answers.get(timeout=seconds)


def infer(requests):
    text = "".join(json.dumps({"image": str(i), "reminder": r}) + "\n" for i, r in requests)
    out = subprocess.run([INFER, "--threads", "2", "--batch"], input=text, capture_output=True, text=True,
                         cwd=ROOT, timeout=600, check=True).stdout
    return [json.loads(line) for line in out.splitlines()]


def assert_same(answer, cli):
    assert answer["type"] == cli["type"]
    for name, p in cli["probabilities"].items():
        assert answer["probabilities"][name] == pytest.approx(p, abs=TOLERANCE), name
    assert len(answer["attention"]) == 196
    assert max(abs(a - b) for a, b in zip(answer["attention"], cli["attention"])) <= TOLERANCE
    assert [(f["row"], f["col"]) for f in answer["focus"]] == [(f["row"], f["col"]) for f in cli["focus"]]
    for key in ("correction", "tokens", "unknown_words", "backend", "precision", "algorithm", "isa"):
        assert answer[key] == cli[key], key


def test_node_answers_like_h2rat_infer_and_survives_malformed_images(graph):
    client = Client(graph)
    expected_colour, expected_grey = infer([(FRAME, REMINDER), (GREY, REMINDER)])
    bgr = cv2.imread(str(FRAME))
    grey = cv2.imread(str(GREY), cv2.IMREAD_UNCHANGED)
    assert bgr.ndim == 3 and grey.ndim == 2

    # bgr8: the answer is h2rat_infer's JSON plus the reminder and the frame it was made on.
    first = client.image(bgr, "bgr8")
    secs = client.publish_frame(first)
    answer = client.ask(REMINDER, secs)
    assert_same(answer, expected_colour)
    assert answer["reminder"] == REMINDER
    frame = answer["frame"]
    assert frame["stamp"] == {"secs": secs, "nsecs": 250} and frame["frame_id"] == "camera"
    assert frame["seq"] == first.header.seq
    assert frame["sequence"] == 1 and frame["timestamp"] == pytest.approx(secs + 250e-9)
    keys = set(expected_colour) - {"line", "truncated"}
    assert set(answer) == keys | {"reminder", "frame"}
    # The overlay of that answer: the frame (448 wide, a caption strip on top) with the heat map, bgr8.
    while True:
        overlay = client.overlays.get(timeout=60)
        if overlay.header.stamp.secs == secs:
            break
    assert overlay.encoding == "bgr8" and overlay.width == bgr.shape[1] and overlay.height >= bgr.shape[0]
    assert overlay.step == overlay.width * 3 and len(overlay.data) == overlay.step * overlay.height

    # Malformed images: each a ROS error naming the problem, none reaches the engine.
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    malformed = [
        (client.image(bgr, "32FC1"), "unsupported encoding '32FC1'"),
        (client.image(bgr[:0], "bgr8"), "zero-size image"),
        (client.image(bgr, "bgr8", step=bgr.shape[1] * 3 - 1), "step 1343 is shorter than a row (448 x 3 = 1344"),
        (client.image(bgr, "bgr8", step=bgr.shape[1] * 3 + 4), "data has 602112 bytes, not step * height = 1348 x"),
        (client.image(rgb, "rgb8", data=rgb.tobytes()[:-7]), "data has 602105 bytes, not step * height = 1344 x"),
    ]
    for msg, message in malformed:
        line = f"on /camera/image_raw skipped: {message}"
        for _attempt in range(30):  # the node keeps only the newest image in its queue: resend until logged
            client.publish_frame(msg)
            deadline = time.monotonic() + 2
            while line not in graph.log("h2rat_ros") and time.monotonic() < deadline:
                time.sleep(0.1)
            if line in graph.log("h2rat_ros"):
                break
        assert line in graph.log("h2rat_ros"), (line, graph.log("h2rat_ros"))
    assert graph.node.poll() is None, "h2rat_ros died on a malformed image"
    # ... and it still answers, on the last good frame.
    again = client.ask(REMINDER, secs)
    assert_same(again, expected_colour)

    # rgb8 (the same pixels in the other order) and mono8.
    secs = client.publish_frame(client.image(rgb, "rgb8"))
    assert_same(client.ask(REMINDER, secs), expected_colour)
    secs = client.publish_frame(client.image(grey, "mono8"))
    mono = client.ask(REMINDER, secs)
    assert_same(mono, expected_grey)
    assert mono["frame"]["sequence"] == 3  # the Monitor saw three frames: the malformed ones never reached it

    # A reminder with no words: an error on the topic, and the node goes on.
    client.reminder_pub.publish(client.String("?!"))
    deadline = time.monotonic() + 60
    while True:
        refusal = client.next_answer()
        if "error" in refusal or time.monotonic() > deadline:
            break
    assert refusal["code"] == "invalid_argument" and "no words" in refusal["error"] and refusal["reminder"] == "?!"
    assert_same(client.ask(REMINDER, secs), expected_grey)


def test_node_without_a_model_says_so_and_exits(graph, tmp_path):
    missing = tmp_path / "missing.safetensors"
    p = graph.start("h2rat_ros_no_model", [NODE, "__name:=h2rat_no_model", f"_model:={missing}"])
    assert p.wait(120) == 1
    assert f"cannot load the model {missing}" in graph.log("h2rat_ros_no_model")
