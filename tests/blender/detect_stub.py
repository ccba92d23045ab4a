"""A stubbed landmark model for the shot tests of Detect Markers (test_detect_shot.py), also run as
`-m core detect` in a stand-in Detector Python: no bpy here.

Its shot is FRAMES frames of WIDTH x HEIGHT pixels whatever file it is given (a movie's frame, or a
sequence's image by the number in its name). On frame i a person stands with the top-left of their
rectangle at PERSON(i): label-1 pixels the model finds in whatever crop it is shown, so following
the person frame to frame crops around them as MediaPipe's would; their top row (the head) is green,
and like MediaPipe's person detector the model misses them lying or upside down (in a crop turned by
a quarter or a half). On odd frames they stand lower,
so their ankles are below the image (null joints); frames in NOBODY have no one.
"""

import re

import numpy as np

WIDTH, HEIGHT, FRAMES = 160, 120, 6
SIZE = (40, 90)                                    # the rectangle: head to shins
WEAK = 16                                          # the right wrist: seen at visibility 0.3
CANON = np.full((33, 2), 0.5)                      # the landmarks in the rectangle's unit square
CANON[0:11] = (0.5, 0.0)                           # the face, at the top
CANON[17:23] = [(1.0, 0.6), (0.0, 0.6)] * 3        # the hands too: the markers' box spans the rectangle
CANON[11:17] = [(0.65, 0.2), (0.35, 0.2), (0.75, 0.38), (0.25, 0.38), (1.0, 0.55), (0.0, 0.55)]   # wrists at the sides
CANON[23:29] = [(0.6, 0.55), (0.4, 0.55), (0.6, 0.85), (0.4, 0.85), (0.6, 1.2), (0.4, 1.2)]
CANON[29:33] = CANON[[27, 28, 27, 28]]


def person(i):
    return np.array([30.0 + 8 * i, 5.0 + (20.0 if i % 2 else 0.0)])


def landmarks_at(i) -> np.ndarray:
    """(33, 2) pixels of the person on frame i, in the whole frame."""
    return person(i) + CANON * SIZE


def frame(i, nobody=()) -> np.ndarray:
    rgb = np.zeros((HEIGHT, WIDTH, 3), np.uint8)
    if i not in nobody:
        x0, y0 = person(i).astype(int)
        rgb[y0:y0 + SIZE[1], x0:x0 + SIZE[0], 0] = 1
        rgb[y0, x0:x0 + SIZE[0], 1] = 1
    return rgb


class Stub:
    """core.detect.MediaPipeDetector's interface on the frames above."""

    def __init__(self, landmarks_type, nobody=()):
        self.Landmarks, self.nobody = landmarks_type, set(nobody)
        self.shown, self.read, self.closed = [], [], False

    def movie_frames(self, path, every=1):
        for i in range(0, FRAMES, every):
            self.read.append(i)
            yield i, frame(i, self.nobody)

    def read_image(self, path):
        i = int(re.findall(r"\d+", str(path).rsplit("/", 1)[-1])[-1]) - 1    # ref_0001.png: frame 0
        self.read.append(i)
        return frame(i, self.nobody)

    def landmarks(self, rgb, expected=False):
        self.shown.append(rgb.shape[:2])
        rows, cols = np.nonzero(rgb[:, :, 0] == 1)
        if not len(rows):
            return None
        size = np.array([np.ptp(cols) + 1, np.ptp(rows) + 1])
        head = np.nonzero((rgb[:, :, 0] == 1) & (rgb[:, :, 1] == 1))[0]
        if size[0] > size[1] or (len(head) and head.min() != rows.min()):
            return None
        points = np.array([cols.min(), rows.min()]) + CANON * size
        visibility = np.full(33, 0.9)
        visibility[WEAK] = 0.3
        world = np.zeros((33, 3))
        world[[11, 23]], world[[12, 24]] = (0.2, 0, 0), (-0.2, 0, 0)       # the person's left to image right: front
        return self.Landmarks(points, visibility, world)

    def close(self):
        self.closed = True
