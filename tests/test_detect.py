"""`python -m core detect` (CONTRACT §6, issue 11) driven with a stubbed landmark model: the figure
format, null joints, --box, following a person through a movie, file naming and exit codes; the
detector blocked (exit 2, one line); and, where the detector and ../shared are both present, the
real detector on a labelled photo."""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import core.detect as detect
from core.body import JOINTS, view_angle, view_rotation
from core.figure import parse_figure
from tests import cli_run

PHOTOS = Path(__file__).resolve().parents[2] / "shared" / "data" / "photos"

# The stub's person, 33 landmarks in its rectangle's unit square (x right, y down). The rectangle
# spans head to shins: the ankles lie below it, so a person standing on the image's lower edge has
# them outside the image.
CANON = np.full((33, 2), 0.5)
CANON[0:11] = (0.5, 0.08)                                  # the face
CANON[[11, 12, 13, 14, 15, 16]] = [(0.65, 0.2), (0.35, 0.2), (0.75, 0.38), (0.25, 0.38),
                                   (0.8, 0.55), (0.2, 0.55)]   # shoulders, elbows, wrists (left first)
CANON[17:23] = [(0.98, 0.6), (0.02, 0.6)] * 3               # the hands, at the rectangle's sides
CANON[[23, 24, 25, 26, 27, 28]] = [(0.6, 0.55), (0.4, 0.55), (0.6, 0.85), (0.4, 0.85), (0.6, 1.2), (0.4, 1.2)]
CANON[29:33] = CANON[[27, 28, 27, 28]]                     # the feet
WEAK = 16                                                  # the right wrist: seen at visibility 0.3


class StubDetector:
    """The detector's interface (core.detect.MediaPipeDetector) on made-up pixels.

    An image is an .npy array under any suffix (a movie: frames x H x W x 3). A person is a
    rectangle of pixels whose red value is their label, whose green value is the root direction k
    they are seen from, and whose blue value is half their whole width where the image's right edge
    cuts them (else 0), plus 128 on their top row (the head); the model finds the largest one in
    the image it is shown (the most prominent person) and gives 3D landmarks seen from k. Like
    MediaPipe's person detector it misses a person lying or upside down there: a rectangle wider
    than tall, or with the head row not at its top."""

    def __init__(self):
        self.closed, self.shown = False, []

    def read_image(self, path):
        try:
            return np.load(path)
        except (OSError, ValueError, EOFError):
            return None

    def movie_frames(self, path, every=1):
        frames = self.read_image(path)
        for i in range(0 if frames is None else len(frames)):
            if i % every == 0:
                yield i, frames[i]

    def landmarks(self, rgb, expected=False):
        self.shown.append(rgb.shape[:2])
        labels, counts = np.unique(rgb[:, :, 0][rgb[:, :, 0] > 0], return_counts=True)
        if not len(labels):
            return None
        if (labels == 99).any():
            raise RuntimeError("the stub's model fails")
        rows, cols = np.nonzero(rgb[:, :, 0] == labels[np.argmax(counts)])
        k, half_width = int(rgb[rows[0], cols[0], 1]), int(rgb[rows[0], cols[0], 2]) % 128
        corner = np.array([cols.min(), rows.min()])
        size = np.array([2 * half_width or np.ptp(cols) + 1, np.ptp(rows) + 1])
        head = rows[rgb[rows, cols, 2] >= 128]
        if np.ptp(cols) > np.ptp(rows) or (len(head) and head.min() != rows.min()):
            return None
        points = corner + CANON * size
        visibility = np.full(33, 0.95)
        visibility[WEAK] = 0.3
        return detect.Landmarks(points, visibility, world_seen_from(k))

    def close(self):
        self.closed = True


def world_seen_from(k):
    """MediaPipe's 3D landmarks (x right, y down, z away) of the stub's person seen from k."""
    body = np.column_stack([(CANON[:, 0] - 0.5) * 0.8, (1 - CANON[:, 1]) * 1.7, np.zeros(33)])  # faces +Z
    camera = body @ view_rotation(view_angle(k)).T
    return camera * (1, -1, -1)


def image(width=200, height=300, people=()):
    """Pixels with people: (label, k, x0, y0, x1, y1) rectangles, perhaps beyond the image's right edge."""
    rgb = np.zeros((height, width, 3), np.uint8)
    for label, k, x0, y0, x1, y1 in people:
        rgb[y0:y1, x0:x1] = (label, k, (x1 - x0) // 2 if x1 > width else 0)
        rgb[y0, x0:x1, 2] += 128
    return rgb


def save(path, array):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as f:
        np.save(f, array)
    return path


@pytest.fixture
def stub(monkeypatch):
    detector = StubDetector()
    monkeypatch.setattr(detect, "load_detector", lambda: detector)
    return detector


def run_main(*argv):
    """(status, stderr) of `python -m core ARGV...`."""
    status, _, err = cli_run.run_main(argv)
    return status, err


def figures(folder):
    return {p.name: json.loads(p.read_text()) for p in sorted(Path(folder).glob("*.json"))}


# ------------------------------------------------------------------ the figure


def test_a_figure_in_the_format_with_every_confidence_and_midpoints(tmp_path, stub):
    photo = save(tmp_path / "in" / "photo.png", image(people=[(1, 2, 50, 40, 150, 200)]))
    status, err = run_main("detect", photo, "-o", tmp_path / "out")
    assert status == 0 and err == ""
    data = figures(tmp_path / "out")["photo.json"]
    fig = parse_figure(data, "photo.json")
    assert data["image"] == {"width": 200, "height": 300, "path": str(photo.absolute())}
    assert set(data["joints"]) == set(JOINTS) and set(data["confidence"]) == set(JOINTS)
    assert fig.root_direction == 2 and data["root_direction"] == 2
    j = {n: np.array(p) for n, p in data["joints"].items()}
    assert np.allclose(j["left_wrist"], (50 + 0.8 * 100, 40 + 0.55 * 160), atol=0.01)
    assert np.allclose(j["pelvis"], (j["left_hip"] + j["right_hip"]) / 2, atol=0.01)
    assert np.allclose(j["neck"], (j["left_shoulder"] + j["right_shoulder"]) / 2, atol=0.01)
    c = data["confidence"]
    assert c["right_wrist"] == 0.3 and c["left_wrist"] == 0.95 and fig.confidence[JOINTS.index("right_wrist")] == 0.3
    # how far off the markers are: the detector's measured error, a share of the person's extent
    points = np.array([p for p in j.values()])
    extent = (points.max(axis=0) - points.min(axis=0)).max()
    assert fig.marker_noise_px == data["marker_noise_px"] == pytest.approx(0.07 * extent, abs=0.01)
    assert stub.closed


def test_joints_outside_the_image_are_null_with_confidence_0(tmp_path, stub):
    photo = save(tmp_path / "low.png", image(people=[(1, 1, 50, 100, 150, 300)]))   # stands on the lower edge
    assert run_main("detect", photo, "-o", tmp_path / "out") == (0, "")
    data = figures(tmp_path / "out")["low.json"]
    hidden = {n for n, p in data["joints"].items() if p is None}
    assert hidden == {"left_ankle", "right_ankle"}
    assert data["confidence"]["left_ankle"] == 0 and data["confidence"]["left_knee"] == 0.95
    parse_figure(data, "low.json")                     # still a figure core reconstructs


def test_a_person_cut_by_the_image_edge_keeps_pelvis_and_neck_and_reconstructs(tmp_path, stub):
    # the person's left half (image right) cut off by the image's right edge: the left hip is not
    # seen, but the model located it, so the pelvis is the hips' midpoint, at their lower visibility
    photo = save(tmp_path / "cut.png", image(width=100, people=[(1, 1, 20, 10, 180, 150)]))
    assert run_main("detect", photo, "-o", tmp_path / "out") == (0, "")
    data = figures(tmp_path / "out")["cut.json"]
    joints = data["joints"]
    assert joints["left_hip"] is None and data["confidence"]["left_hip"] == 0
    assert joints["pelvis"] == [20 + 0.5 * 160, 10 + 0.55 * 140] and data["confidence"]["pelvis"] == 0.95
    assert run_main("reconstruct", tmp_path / "out" / "cut.json", "--library", "builtin",
                    "-o", tmp_path / "cut.jsonl") == (0, "")


def test_the_detectors_3d_goes_along_in_the_camera_frame(tmp_path, stub):
    photo = save(tmp_path / "photo.png", image(people=[(1, 3, 50, 40, 150, 200)]))
    assert run_main("detect", photo, "-o", tmp_path / "out") == (0, "")
    data = figures(tmp_path / "out")["photo.json"]
    world = parse_figure(data, "photo.json").detector_joints3d
    expected = world_seen_from(3) * (1, -1, -1)                # y up, z toward the camera
    for name, i in detect.LANDMARK.items():
        assert np.allclose(world[JOINTS.index(name)], expected[i], atol=1e-4)
    assert np.allclose(world[JOINTS.index("neck")], expected[[11, 12]].mean(axis=0), atol=1e-4)


@pytest.mark.parametrize("k", range(1, 9))
def test_the_root_direction_from_the_3d_landmarks(k):
    assert detect.root_direction(world_seen_from(k)) == k
    turned = world_seen_from(k) @ np.array([[math.cos(0.3), 0, math.sin(0.3)], [0, 1, 0],
                                            [-math.sin(0.3), 0, math.cos(0.3)]])   # 17 degrees off: same step
    assert detect.root_direction(turned) == k
    assert detect.root_direction(None) == "auto"


# ------------------------------------------------------------------ which person


def test_the_most_prominent_person_or_the_one_in_the_box(tmp_path, stub):
    people = [(1, 1, 10, 10, 60, 100), (2, 5, 100, 20, 190, 250)]        # a small one, a large one
    photo = save(tmp_path / "two.png", image(people=people))
    assert run_main("detect", photo, "-o", tmp_path / "big") == (0, "")
    assert figures(tmp_path / "big")["two.json"]["root_direction"] == 5
    looks = len(stub.shown)
    assert run_main("detect", photo, "-o", tmp_path / "small", "--box", 10, 10, 60, 100) == (0, "")
    small = figures(tmp_path / "small")["two.json"]
    assert small["root_direction"] == 1 and small["joints"]["neck"][0] < 60
    assert stub.shown[looks] == (90, 50)                                # the model saw the box first


def test_a_person_outside_the_box_is_not_the_boxs_so_the_box_is_grown():
    class Model:          # finds someone beside the box in the box, the box's person in the grown box
        def __init__(self):
            self.shown = []

        def landmarks(self, rgb, expected=False):
            self.shown.append((rgb.shape[:2], expected))
            corner = {(160, 100): (-40, 50), (240, 150): (60, 50)}.get(rgb.shape[:2])
            return None if corner is None else detect.Landmarks(np.array(corner) + CANON * (20, 100), np.ones(33))

    model = Model()
    found = detect.find_person(model, np.zeros((300, 200, 3), np.uint8), (50, 40, 150, 200))
    box, turned, grown, grown_turned = ((160, 100), True), ((100, 160), True), ((240, 150), True), ((150, 240), True)
    assert model.shown == [box, turned] * 2 + [grown, grown_turned] * 2  # the box, then grown by 25% per side,
    #                                                                      each turned by 0, 1, 2, 3 quarters
    assert np.allclose(found.points[11], (25 + 60 + 0.65 * 20, 0 + 50 + 0.2 * 100))  # + the grown crop's corner
    assert detect.find_person(model, np.zeros((300, 200, 3), np.uint8), (0, 0, 100, 160)) is None  # nobody in it
    assert detect.find_person(model, np.zeros((300, 200, 3), np.uint8), None) is None
    assert model.shown[-1] == ((300, 200), False)                       # no box: one sure detection only


@pytest.mark.parametrize("turns", range(4))
def test_a_turned_look_is_turned_back(turns):
    # pixels (x, y) of a 7 x 5 image, found at their centres on the image turned by np.rot90
    rgb = np.zeros((5, 7, 3), np.uint8)
    pixels = np.array([(0, 0), (6, 1), (2, 4), (5, 3)])
    rgb[pixels[:, 1], pixels[:, 0], 0] = np.arange(1, 5)
    turned = np.rot90(rgb, turns)
    seen = np.array([np.argwhere(turned[:, :, 0] == i)[0][::-1] for i in range(1, 5)]) + 0.5
    world = np.column_stack([seen - seen[0], np.arange(4.0)])          # in the turned camera's frame
    back = detect.Landmarks(seen, np.ones(4), world).turned_back(turns, 7, 5)
    assert np.allclose(back.points, pixels + 0.5)
    # the 3D turns with the image: its x, y are the image's directions, its z (depth) unchanged
    assert np.allclose(back.world[:, :2], back.points - back.points[0]) and np.allclose(back.world[:, 2], range(4))


def test_a_lying_person_is_found_turned_and_turned_back(tmp_path, stub):
    photo = save(tmp_path / "floor.png", image(width=300, height=200, people=[(1, 3, 40, 80, 260, 150)]))
    assert run_main("detect", photo, "-o", tmp_path / "whole")[0] == 2      # missed upright: no figure
    status, err = run_main("detect", photo, "-o", tmp_path / "out", "--box", 20, 60, 280, 170)
    assert status == 0, err
    joints = {n: np.array(p) for n, p in figures(tmp_path / "out")["floor.json"]["joints"].items() if p is not None}
    for name in ("neck", "pelvis", "left_shoulder", "right_knee"):
        assert 40 <= joints[name][0] <= 260 and 80 <= joints[name][1] <= 150, name   # on the person
    along = joints["neck"] - joints["pelvis"]
    assert abs(along[0]) > 5 * abs(along[1])                            # the torso lies along the floor
    assert (260, 110) in stub.shown                                     # a turned look found them


class Painted:
    """A landmark model reading people painted as pixels (red: the landmark's index + 1, green: the
    person), turned or not: the n-th look finds person n % 2 + 1 (the nearer player in one look, the
    user's in another, as MediaPipe reads two looks at one box)."""

    def __init__(self):
        self.looks, self.found = 0, []

    def landmarks(self, rgb, expected=False):
        person, self.looks = self.looks % 2 + 1, self.looks + 1
        points = np.full((33, 2), np.nan)
        for i in range(33):
            at = np.argwhere((rgb[:, :, 0] == i + 1) & (rgb[:, :, 1] == person))
            if len(at):
                points[i] = at[0][::-1] + 0.5
        seen = ~np.isnan(points[:, 0])
        points[~seen] = points[seen].mean(axis=0)                        # a guess where it sees nothing
        self.found.append(detect.Landmarks(points, np.where(seen, 0.9, 0.1)))
        return self.found[-1]


def paint(rgb, person, corner, size):
    for i, (u, v) in enumerate(CANON):
        x, y = int(corner[0] + u * size[0]), int(corner[1] + v * size[1])
        if 0 <= x < rgb.shape[1] and 0 <= y < rgb.shape[0]:
            rgb[y, x] = (i + 1, person, 0)


def test_where_two_people_share_the_box_the_one_it_frames_is_taken():
    rgb = np.zeros((400, 300, 3), np.uint8)
    paint(rgb, 1, (60, 60), (160, 300))              # the nearer player: torso in the box, larger, cut by it
    paint(rgb, 2, (110, 120), (60, 120))             # the user's person, framed by the box
    box = (90, 100, 190, 280)
    model = Painted()
    found = detect.find_person(model, rgb, box)
    assert model.looks == 2                          # the second look framed them clearly (CLEAR_FIT)
    assert np.allclose(found.points[11], (110 + int(0.65 * 60) + 0.5, 120 + int(0.2 * 120) + 0.5))
    nearer = model.found[0].shifted(box[:2])         # the first look's, in the box too, but it fits worse
    assert detect.in_box(nearer, box) and detect.fit(nearer, box) < detect.fit(found, box) < 1.0


def test_a_person_who_fills_the_box_costs_one_look(tmp_path, stub):
    photo = save(tmp_path / "one.png", image(people=[(1, 2, 50, 40, 150, 200)]))
    landmarks = detect.Landmarks(np.array((50, 40)) + CANON * (100, 160), np.ones(33))
    box = detect.grown(np.concatenate([landmarks.points.min(axis=0), landmarks.points.max(axis=0)]))
    assert detect.fit(landmarks, box) == pytest.approx(1.0)
    found = detect.find_person(stub, stub.read_image(photo), box)
    assert len(stub.shown) == 1 and np.allclose(found.points, landmarks.points)


def test_a_movie_follows_the_person_of_the_previous_frame(tmp_path, stub):
    frames = np.stack([image(width=300, people=[(1, 3, 20 + 5 * t, 30, 80 + 5 * t, 150),
                                                (2, 7, 190, 20, 290, 290)]) for t in range(6)])
    movie = save(tmp_path / "clip.mp4", frames)
    status, err = run_main("detect", movie, "-o", tmp_path / "out", "--box", 20, 30, 80, 150, "--every", 2)
    assert status == 0, err
    out = figures(tmp_path / "out")
    assert sorted(out) == ["clip_00000.json", "clip_00002.json", "clip_00004.json"]
    for name, t in (("clip_00000.json", 0), ("clip_00002.json", 2), ("clip_00004.json", 4)):
        data = out[name]
        assert data["frame"] == t and data["image"]["path"] == str(movie.absolute())
        assert data["root_direction"] == 3                       # the small person, never the large one
        assert abs(data["joints"]["neck"][0] - (50 + 5 * t)) < 1
        assert parse_figure(data, name).frame == t


# ------------------------------------------------------------------ files and folders


def test_file_naming_folders_sorted_and_shared_stems(tmp_path, stub):
    person = image(people=[(1, 1, 50, 40, 150, 200)])
    for name in ("b.jpg", "a.png", "notes.txt"):
        save(tmp_path / "day1" / name, person)
    save(tmp_path / "day2" / "a.png", person)
    save(tmp_path / "solo.jpeg", person)
    out = tmp_path / "new" / "nested"                            # created if missing
    status, err = run_main("detect", tmp_path / "day1", tmp_path / "day2" / "a.png", tmp_path / "solo.jpeg",
                           tmp_path / "day1" / "b.jpg", "-o", out)
    assert status == 0, err
    assert sorted(figures(out)) == ["b.json", "day1_a.json", "day2_a.json", "solo.json"]


def test_two_inputs_that_would_write_one_file_are_refused(tmp_path, stub):
    person = image(people=[(1, 1, 50, 40, 150, 200)])
    first, second = save(tmp_path / "x" / "a.png", person), save(tmp_path / "y" / "x" / "a.jpg", person)
    status, err = run_main("detect", first, second, "-o", tmp_path / "out")
    assert status == 2 and err.count("\n") == 1 and "x_a.json" in err
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------ exit codes


def test_no_person_writes_no_figure_one_line_and_exit_2_at_the_end(tmp_path, stub):
    empty = save(tmp_path / "empty.png", image())
    broken = tmp_path / "broken.png"
    broken.write_bytes(b"not an image")
    good = save(tmp_path / "good.png", image(people=[(1, 1, 50, 40, 150, 200)]))
    status, err = run_main("detect", empty, broken, good, "-o", tmp_path / "out")
    assert status == 2
    assert err.splitlines() == [f"error: {empty}: no person found", f"error: {broken}: cannot read it as an image"]
    assert sorted(figures(tmp_path / "out")) == ["good.json"]


def test_a_box_that_misses_the_image_and_an_unreadable_movie(tmp_path, stub):
    good = save(tmp_path / "good.png", image(people=[(1, 1, 50, 40, 150, 200)]))
    movie = tmp_path / "clip.mov"
    movie.write_bytes(b"")
    status, err = run_main("detect", good, movie, "-o", tmp_path / "out", "--box", 500, 500, 600, 600)
    assert status == 2 and len(err.splitlines()) == 2 and "outside the 200 x 300 image" in err
    assert "cannot read it as a movie" in err and not figures(tmp_path / "out")


@pytest.mark.parametrize("argv, message", [
    (["missing.png"], "no such image"),
    (["good.png", "--box", "10", "10", "5", "50"], "X1 > X0"),
    (["good.png", "--box", "10", "10", "nan", "50"], "finite"),
    (["good.png", "--every", "0"], "--every"),
    (["empty_folder"], "holds no images"),
])
def test_bad_arguments_exit_2_with_one_line(tmp_path, stub, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    save(tmp_path / "good.png", image(people=[(1, 1, 50, 40, 150, 200)]))
    (tmp_path / "empty_folder").mkdir()
    status, err = run_main("detect", *argv, "-o", "out")
    assert status == 2 and len(err.splitlines()) == 1 and message in err and "Traceback" not in err


def test_an_output_that_is_a_file_exits_2(tmp_path, stub):
    good = save(tmp_path / "good.png", image(people=[(1, 1, 50, 40, 150, 200)]))
    (tmp_path / "out").write_text("mine")
    status, err = run_main("detect", good, "-o", tmp_path / "out")
    assert status == 2 and len(err.splitlines()) == 1 and (tmp_path / "out").read_text() == "mine"


def test_an_internal_failure_exits_1_and_the_run_goes_on(tmp_path, stub):
    bad = save(tmp_path / "bad.png", image(people=[(99, 1, 50, 40, 150, 200)]))
    good = save(tmp_path / "good.png", image(people=[(1, 1, 50, 40, 150, 200)]))
    status, err = run_main("detect", bad, good, "-o", tmp_path / "out")
    assert status == 1 and len(err.splitlines()) == 1 and "internal error" in err and "please report it" in err
    assert sorted(figures(tmp_path / "out")) == ["good.json"]


def test_without_the_detector_exit_2_and_one_line(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "mediapipe", None)           # the import blocked
    good = save(tmp_path / "good.png", image(people=[(1, 1, 50, 40, 150, 200)]))
    status, err = run_main("detect", good, "-o", tmp_path / "out")
    assert status == 2 and len(err.splitlines()) == 1 and "make setup-detect" in err
    assert not figures(tmp_path / "out")


def test_core_imports_without_the_detector():
    # core.detect itself needs numpy only: the detector is imported inside load_detector
    source = Path(detect.__file__).read_text()
    top = [line for line in source.splitlines() if line.startswith(("import ", "from "))]
    assert not [line for line in top if "mediapipe" in line or "cv2" in line]


# ------------------------------------------------------------------ the real detector


def _real_detector_or_skip():
    for module in ("cv2", "mediapipe"):
        pytest.importorskip(module, reason="the 2D pose detector is not installed (make setup-detect; "
                                           "it has no wheel for some platforms)")


def test_real_images_and_movies_are_read_with_opencv(tmp_path):
    cv2 = pytest.importorskip("cv2", reason="OpenCV comes with the detector (make setup-detect)")
    reader = detect.MediaPipeDetector.__new__(detect.MediaPipeDetector)    # its readers, not its model
    reader.cv2 = cv2
    rgb = image(width=64, height=48, people=[(200, 1, 10, 10, 30, 40)])
    assert cv2.imwrite(str(tmp_path / "a.png"), rgb[:, :, ::-1])
    assert np.array_equal(reader.read_image(tmp_path / "a.png"), rgb)
    writer = cv2.VideoWriter(str(tmp_path / "m.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10, (64, 48))
    for _ in range(5):
        writer.write(rgb[:, :, ::-1])
    writer.release()
    frames = list(reader.movie_frames(tmp_path / "m.avi", every=2))
    assert [i for i, _ in frames] == [0, 2, 4] and frames[0][1].shape == (48, 64, 3)
    (tmp_path / "junk.png").write_bytes(b"junk")
    assert reader.read_image(tmp_path / "junk.png") is None


@pytest.mark.skipif(not PHOTOS.is_dir(), reason="no labelled photos in ../shared/data/photos")
def test_the_detector_finds_the_labelled_person_on_a_photo(tmp_path):
    _real_detector_or_skip()
    from benchmarks.detect import load_people, match

    person = next(p for p in load_people(PHOTOS, ["mhp"]) if p.image.name == "10084.jpg")
    status, err = run_main("detect", person.image, "-o", tmp_path, "--box", *person.box())
    assert status == 0, err
    data = figures(tmp_path)["10084.json"]
    parse_figure(data, "10084.json")
    found, error = match(person, data)
    assert found and error <= 0.06, error
