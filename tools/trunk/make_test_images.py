#!/usr/bin/python3
"""Draws h2rat's small synthetic test frames (tests/vision/images/): our own scenes, drawn with numpy, so the
repository holds no third-party pictures. Deterministic: re-running writes identical files.

  /usr/bin/python3 tools/trunk/make_test_images.py [--out tests/vision/images]

  cup_on_table.png   448x448 RGB  a white cup with a handle on a wooden table, a red block beside it
  shapes.png         448x448 RGB  circles, a square, a triangle, a ring and a checkerboard on a gradient
  gripper_grey.png   448x448 grey two gripper fingers over a ball, radial light
  wide_frame.png     640x360 RGB  a wide camera frame (needs resizing), a cup and a gripper
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from png_io import write_png  # noqa: E402

SUPERSAMPLE = 3  # draw at 3x and average: anti-aliased edges, like a camera's


class Canvas:
    def __init__(self, width, height, channels=3):
        self.w, self.h = width * SUPERSAMPLE, height * SUPERSAMPLE
        self.img = np.zeros((self.h, self.w, channels), dtype=np.float64)
        ys, xs = np.mgrid[0:self.h, 0:self.w]
        # coordinates in output pixels, so shapes are specified at the final size
        self.x = (xs + 0.5) / SUPERSAMPLE
        self.y = (ys + 0.5) / SUPERSAMPLE

    def fill(self, mask, colour):
        self.img[mask] = colour

    def vertical_gradient(self, top, bottom, y0=0, y1=None):
        y1 = self.h / SUPERSAMPLE if y1 is None else y1
        t = np.clip((self.y - y0) / (y1 - y0), 0, 1)[..., None]
        mask = (self.y >= y0) & (self.y < y1)
        grad = (1 - t) * np.asarray(top, float) + t * np.asarray(bottom, float)
        self.img[mask] = grad[mask]

    def ellipse(self, cx, cy, rx, ry):
        return ((self.x - cx) / rx) ** 2 + ((self.y - cy) / ry) ** 2 <= 1

    def rect(self, x0, y0, x1, y1):
        return (self.x >= x0) & (self.x < x1) & (self.y >= y0) & (self.y < y1)

    def polygon(self, points):
        """Convex polygon, points counter-clockwise or clockwise."""
        inside_pos = np.ones((self.h, self.w), bool)
        inside_neg = np.ones((self.h, self.w), bool)
        n = len(points)
        for i in range(n):
            (ax, ay), (bx, by) = points[i], points[(i + 1) % n]
            cross = (bx - ax) * (self.y - ay) - (by - ay) * (self.x - ax)
            inside_pos &= cross >= 0
            inside_neg &= cross <= 0
        return inside_pos | inside_neg

    def result(self):
        s = SUPERSAMPLE
        h, w, c = self.h // s, self.w // s, self.img.shape[2]
        small = self.img.reshape(h, s, w, s, c).mean(axis=(1, 3))
        out = np.clip(np.rint(small), 0, 255).astype(np.uint8)
        return out[..., 0] if c == 1 else out


def draw_cup(c, cx, base_y, width, height, body=(235, 235, 228)):
    top_y = base_y - height
    c.fill(c.ellipse(cx + 0.1 * width, base_y + 4, 0.75 * width, 0.12 * width), (70, 50, 35))  # shadow
    # handle: a ring on the right
    hx, hy, r = cx + 0.5 * width, top_y + 0.45 * height, 0.28 * height
    ring = c.ellipse(hx, hy, r, r * 1.1) & ~c.ellipse(hx, hy, r * 0.6, r * 0.7)
    c.fill(ring & (c.x > cx), (215, 215, 208))
    # tapered body with a vertical shading
    taper = c.polygon([(cx - 0.5 * width, top_y), (cx + 0.5 * width, top_y), (cx + 0.4 * width, base_y),
                       (cx - 0.4 * width, base_y)])
    shade = np.clip(1.0 - 0.35 * np.abs(c.x - cx + 0.15 * width) / width, 0.6, 1.0)[..., None]
    c.img[taper] = (np.asarray(body, float) * shade)[taper]
    c.fill(c.ellipse(cx, base_y, 0.4 * width, 0.08 * width) & (c.y > base_y - 1), body)
    c.fill(c.ellipse(cx, top_y, 0.5 * width, 0.1 * width), (245, 245, 240))  # rim
    c.fill(c.ellipse(cx, top_y, 0.44 * width, 0.075 * width), (90, 60, 40))  # coffee


def cup_on_table():
    c = Canvas(448, 448)
    c.vertical_gradient((200, 214, 226), (160, 176, 190), 0, 250)          # wall
    c.vertical_gradient((150, 100, 60), (110, 70, 40), 250, 448)           # table
    grain = (np.sin(c.y * 0.9 + 3 * np.sin(c.x * 0.02)) > 0.6) & (c.y >= 250)
    c.img[grain] *= 0.9
    draw_cup(c, 190, 330, 120, 140)
    c.fill(c.polygon([(300, 300), (370, 290), (380, 345), (310, 355)]), (200, 40, 35))  # red block
    c.fill(c.polygon([(300, 300), (370, 290), (365, 280), (298, 288)]), (235, 80, 70))
    return c.result()


def shapes():
    c = Canvas(448, 448)
    c.vertical_gradient((20, 30, 80), (60, 90, 140))
    c.fill(c.ellipse(110, 110, 70, 70), (240, 200, 40))
    c.fill(c.rect(250, 50, 390, 190), (40, 180, 90))
    c.fill(c.polygon([(60, 400), (200, 400), (130, 260)]), (220, 60, 140))
    ring = c.ellipse(320, 320, 80, 80) & ~c.ellipse(320, 320, 45, 45)
    c.fill(ring, (250, 250, 250))
    checker = c.rect(220, 220, 300, 300) & ((np.floor(c.x / 10) + np.floor(c.y / 10)) % 2 == 0)
    c.fill(checker, (10, 10, 10))
    return c.result()


def gripper_grey():
    c = Canvas(448, 448, channels=1)
    r = np.hypot(c.x - 180, c.y - 120)
    c.img[..., 0] = np.clip(220 - 0.45 * r, 40, 255)
    c.fill(c.ellipse(224, 320, 70, 70), 90)                  # ball
    c.fill(c.ellipse(204, 300, 20, 20), 170)                 # highlight
    c.fill(c.rect(120, 0, 328, 70), 60)                      # wrist
    c.fill(c.polygon([(130, 70), (175, 70), (165, 250), (140, 250)]), 30)   # left finger
    c.fill(c.polygon([(273, 70), (318, 70), (308, 250), (283, 250)]), 30)   # right finger
    return c.result()


def wide_frame():
    c = Canvas(640, 360)
    c.vertical_gradient((190, 200, 210), (150, 160, 170), 0, 200)
    c.vertical_gradient((120, 120, 125), (90, 90, 95), 200, 360)
    draw_cup(c, 420, 300, 90, 110, body=(60, 110, 200))
    c.fill(c.rect(150, 0, 230, 90), (50, 50, 55))
    c.fill(c.polygon([(150, 90), (180, 90), (175, 200), (158, 200)]), (70, 70, 75))
    c.fill(c.polygon([(200, 90), (230, 90), (222, 200), (205, 200)]), (70, 70, 75))
    return c.result()


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="tests/vision/images")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name, draw in [("cup_on_table", cup_on_table), ("shapes", shapes), ("gripper_grey", gripper_grey),
                       ("wide_frame", wide_frame)]:
        path = os.path.join(args.out, name + ".png")
        write_png(path, draw())
        print(f"make_test_images: wrote {path} ({os.path.getsize(path)} bytes)")


if __name__ == "__main__":
    main()
