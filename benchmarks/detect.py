"""The 2D pose detector (core.detect) on the labelled photos of ../shared/data/photos (issue 11).

    .venv/bin/python benchmarks/detect.py ../shared/data/photos [--half dev|test] [--quick] [--list]
                                          [--renders out/samples] [--sheets DIR]

The photos' SOURCE.md describes the seven data sets (AIC, CrowdPose, OCHuman, MHP, JHMDB,
PoseTrack, Human-Art), all with COCO-style labels. Counted: the people with at least 8 of the 14
joints labelled (pelvis and neck as the midpoints of the hips and of the shoulders where the set
has none). Their box is their labelled keypoints' box grown by 25% per side; "found" means that at
least half of the labelled joints lie within 0.2 box heights of their labels. Printed:

- the share found with the box (`detect --box`) and without (the whole photo);
- the error per joint as a share of the box height, on the people found with the box;
- the hidden-joint flags (confidence below 0.5, or null) against the labels, on AIC, CrowdPose and
  OCHuman (the only sets that mark occluded joints, with v = 1);
- the root direction the detector gives each person (to judge against the photo by eye);
- the time per image (the detector's call, after its one-off import) and the looks at the box it took;
- end to end, on the people found: the reconstruction (built-in library) from the detected markers
  against the one from the labelled markers, as the mean segment angle between them, and both
  against MediaPipe's own 3D (angles, and how many depth signs agree with it);
- with --renders (the demo's sample scenes, `make demo` builds them into out/samples): how many of
  the box-mesh mannequins it finds.

The people are split into two halves by a fixed rule (`split`): DEV, on which core.detect's
parameters are chosen, and TEST, the number that counts. Every figure is printed per half.
--quick leaves out the end-to-end reconstructions (for iterating on DEV); --list prints each person
(found or missed, mean error, looks).

--sheets DIR writes one contact sheet per person: the photo with the detected and the labelled
markers, and the two reconstructions. Nothing of the shared data is written into the repository.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

if __name__ == "__main__":
    from core.blas import one_thread
    one_thread()                     # before numpy loads

import numpy as np  # noqa: E402

from core import detect  # noqa: E402
from core.body import JOINT_INDEX, JOINTS, SEGMENTS  # noqa: E402

MIN_LABELLED = 8
BOX_GROWTH = 0.25
FOUND_WITHIN = 0.2          # box heights
OCCLUSION_SETS = ("aic", "crowdpose", "ochuman")   # v = 1 marks an occluded joint only there
# (folder, annotation file, how its file_name maps into the folder)
SETS = (
    ("aic", "test_aic.json", ""),
    ("crowdpose", "test_crowdpose.json", ""),
    ("ochuman", "test_ochuman.json", ""),
    ("mhp", "test_mhp.json", ""),
    ("jhmdb", "test_jhmdb_sub1.json", ""),
    ("posetrack18", "annotations/test_posetrack18_val.json", ""),
    ("humanart", "test_humanart.json", "HumanArt/images/"),
)
ALIASES = {"thorax": "neck"}          # MHP (MPII order) labels the neck's base as the thorax


@dataclass
class Person:
    set: str
    label: str
    image: Path
    width: int
    height: int
    points: np.ndarray            # (14, 2) labelled pixels, NaN where not labelled
    hidden: np.ndarray            # (14,) labelled as occluded (v = 1)
    keypoints: np.ndarray         # (n, 2) every labelled keypoint of the set (for the box)
    half: str = ""                # "dev" or "test" (split)

    def box(self) -> list:
        """The labelled keypoints' box grown by 25% per side (x0, y0, x1, y1)."""
        lo, hi = self.keypoints.min(axis=0), self.keypoints.max(axis=0)
        grow = BOX_GROWTH * (hi - lo)
        return [float(v) for v in (*(lo - grow), *(hi + grow))]

    def box_height(self) -> float:
        x0, y0, x1, y1 = self.box()
        return y1 - y0

    @property
    def labelled(self) -> np.ndarray:
        return ~np.isnan(self.points[:, 0])


def _name(label: str) -> str:
    name = label.lower().replace("-", "_").replace(" ", "_")
    return ALIASES.get(name, name)


def load_people(photos, sets=None) -> list[Person]:
    """The labelled people of the photos' data sets with at least 8 of the 14 joints labelled."""
    photos, people = Path(photos), []
    for folder, labels, prefix in SETS:
        if sets is not None and folder not in sets:
            continue
        data = json.loads((photos / folder / labels).read_text())
        names = [_name(n) for n in data["categories"][0]["keypoints"]]
        images = {im["id"]: im for im in data["images"]}
        for ann in data["annotations"]:
            kp = np.asarray(ann["keypoints"], dtype=np.float64).reshape(-1, 3)
            marks = {n: p for n, p in zip(names, kp) if p[2] > 0}
            points, hidden = np.full((len(JOINTS), 2), np.nan), np.zeros(len(JOINTS), bool)
            for name, (u, v, flag) in marks.items():
                if name in JOINT_INDEX:
                    points[JOINT_INDEX[name]], hidden[JOINT_INDEX[name]] = (u, v), flag == 1
            for name, (a, b) in detect.MIDPOINTS.items():
                if name not in marks and a in marks and b in marks:
                    points[JOINT_INDEX[name]] = (marks[a][:2] + marks[b][:2]) / 2
                    hidden[JOINT_INDEX[name]] = marks[a][2] == 1 or marks[b][2] == 1
            if (~np.isnan(points[:, 0])).sum() < MIN_LABELLED:
                continue
            im = images[ann["image_id"]]
            path = photos / folder / im["file_name"].removeprefix(prefix)
            people.append(Person(folder, f"{folder}/{im['file_name'].removeprefix(prefix)}#{ann['id']}", path,
                                 int(im["width"]), int(im["height"]), points, hidden,
                                 np.array([p[:2] for p in marks.values()])))
    return split(people)


def split(people: list[Person]) -> list[Person]:
    """DEV / TEST, fixed before any tuning: within each data set its people ordered by the SHA-1 of
    their label (data set, image file name, annotation id), alternately DEV and TEST, so every set
    with two or more people lies in both halves and no half depends on the detector's results."""
    for name in dict.fromkeys(p.set for p in people):
        mine = sorted((p for p in people if p.set == name), key=lambda p: hashlib.sha1(p.label.encode()).hexdigest())
        for i, person in enumerate(mine):
            person.half = ("dev", "test")[i % 2]
    return people


def errors(person: Person, figure: dict) -> np.ndarray:
    """Each joint's distance from its label over the box height (NaN: unlabelled; inf: labelled but
    null in the figure)."""
    out = np.full(len(JOINTS), np.nan)
    for i, name in enumerate(JOINTS):
        if person.labelled[i]:
            p = figure["joints"][name]
            out[i] = np.inf if p is None else np.hypot(*(np.array(p) - person.points[i])) / person.box_height()
    return out


def match(person: Person, figure: dict | None) -> tuple[bool, float]:
    """(found, the mean error over the labelled joints it located, in box heights)."""
    if figure is None:
        return False, float("nan")
    e = errors(person, figure)
    e = e[~np.isnan(e)]
    located = e[np.isfinite(e)]
    return bool((e <= FOUND_WITHIN).sum() * 2 >= len(e)), float(located.mean()) if len(located) else float("nan")


class Counted:
    """The detector, its landmark model's calls counted (the looks find_person takes)."""

    def __init__(self, detector):
        self.detector, self.calls = detector, 0

    def landmarks(self, rgb, expected=False):
        self.calls += 1
        return self.detector.landmarks(rgb, expected)


def detect_person(detector, rgb, path, box):
    """(figure dict or None, Landmarks or None, seconds, looks)."""
    counted = Counted(detector)
    t0 = time.perf_counter()
    found = detect.find_person(counted, rgb, box)
    seconds = time.perf_counter() - t0
    figure = None if found is None else detect.figure_dict(found, rgb.shape[1], rgb.shape[0], path)
    return figure, found, seconds, counted.calls


def world_joints(found) -> np.ndarray:
    """MediaPipe's 3D landmarks as the 14 joints in the contract's camera frame (x right, y up,
    z toward the camera), pelvis and neck as midpoints, pelvis at the origin."""
    camera = found.world * (1.0, -1.0, -1.0)
    joints = np.zeros((len(JOINTS), 3))
    for name, i in detect.LANDMARK.items():
        joints[JOINT_INDEX[name]] = camera[i]
    for name, (a, b) in detect.MIDPOINTS.items():
        joints[JOINT_INDEX[name]] = (joints[JOINT_INDEX[a]] + joints[JOINT_INDEX[b]]) / 2
    return joints - joints[JOINT_INDEX["pelvis"]]


def labelled_figure(person: Person, root_direction) -> dict:
    return {"format": "posture-figure/1", "image": {"width": person.width, "height": person.height},
            "root_direction": root_direction,
            "joints": {n: None if np.isnan(p[0]) else p.tolist() for n, p in zip(JOINTS, person.points)}}


def reconstruction(figure: dict, library, name):
    from core.errors import BadInput
    from core.figure import parse_figure
    from core.reconstruct import reconstruct
    try:
        return reconstruct(parse_figure(figure, name), library)
    except BadInput as exc:
        return exc.problem


def _summary(values) -> str:
    v = np.asarray([x for x in values if np.isfinite(x)])
    return f"mean {100 * v.mean():.1f}%, median {100 * np.median(v):.1f}% (n={len(v)})" if len(v) else "n=0"


def evaluate_photos(photos, sheets=None, halves=("dev", "test"), quick=False, listed=False):
    from core.library import BUILTIN, open_library
    from core.metrics import depth_sign_counts, segment_angle_error_deg

    people = [p for p in load_people(photos) if p.half in halves]
    with detect.native_logs_silenced():
        t0 = time.perf_counter()
        detector = detect.load_detector()
        import_s = time.perf_counter() - t0
        library = None if quick else open_library([BUILTIN])
        rows = []
        for person in people:
            rgb = detector.read_image(person.image)
            with_box, found_box, s_box, looks = detect_person(detector, rgb, person.image, person.box())
            whole, _, s_whole, _ = detect_person(detector, rgb, person.image, None)
            row = {"person": person, "figure": with_box, "box": match(person, with_box), "seconds": (s_box, s_whole),
                   "looks": looks,
                   "whole": match(person, whole), "errors": None if with_box is None else errors(person, with_box)}
            if row["box"][0] and not quick:
                auto = reconstruction(labelled_figure(person, "auto"), library, person.label)
                same = reconstruction(labelled_figure(person, with_box["root_direction"]), library, person.label)
                mine = reconstruction(with_box, library, person.label)
                sure = reconstruction({**with_box, "confidence": None}, library, person.label)
                plain = reconstruction({**with_box, "detector_joints3d": None}, library, person.label)
                mp3d = world_joints(found_box) if found_box.world is not None else None
                row["k"] = (with_box["root_direction"], getattr(auto, "root_direction", None))
                if all(not isinstance(r, str) for r in (auto, same, mine, sure, plain)):
                    row["angles"] = (segment_angle_error_deg(mine.joints3d, auto.joints3d),
                                     segment_angle_error_deg(mine.joints3d, same.joints3d),
                                     segment_angle_error_deg(mine.joints3d, mp3d) if mp3d is not None else np.nan,
                                     segment_angle_error_deg(auto.joints3d, mp3d) if mp3d is not None else np.nan,
                                     segment_angle_error_deg(sure.joints3d, same.joints3d),
                                     segment_angle_error_deg(plain.joints3d, same.joints3d),
                                     segment_angle_error_deg(plain.joints3d, mp3d) if mp3d is not None else np.nan)
                    if mp3d is not None:
                        row["signs"] = (depth_sign_counts(mine.joints3d, mp3d), depth_sign_counts(auto.joints3d, mp3d))
                else:
                    row["failed"] = next(r for r in (auto, same, mine, sure, plain) if isinstance(r, str))
                if sheets:
                    write_sheet(Path(sheets), person, rgb, with_box, mine, auto)
            rows.append(row)
        detector.close()
    for half in halves:
        print(f"==== {half.upper()} ====")
        report([r for r in rows if r["person"].half == half], import_s, listed)


def report(rows, import_s, listed=False):
    n = len(rows)
    print(f"{n} labelled people (>= {MIN_LABELLED} of the 14 joints) on "
          f"{len({r['person'].image for r in rows})} photos of {len({r['person'].set for r in rows})} data sets")
    print(f"found with the box:    {sum(r['box'][0] for r in rows)}/{n}")
    print(f"found on the photo:    {sum(r['whole'][0] for r in rows)}/{n}")
    print("per set, found with the box / on the photo / mean error with the box (box heights):")
    for name in dict.fromkeys(r["person"].set for r in rows):
        mine = [r for r in rows if r["person"].set == name]
        errors_found = [r["box"][1] for r in mine if r["box"][0]]
        print(f"  {name:12s} {sum(r['box'][0] for r in mine)}/{len(mine)}  {sum(r['whole'][0] for r in mine)}/"
              f"{len(mine)}  " + (f"{np.mean(errors_found) * 100:.1f}%" if errors_found else "-"))
    found = [r for r in rows if r["box"][0]]
    print(f"error with the box, people found, mean over each person's located joints: "
          f"{_summary([r['box'][1] for r in found])}")
    e = np.array([r["errors"] for r in found])
    located = np.where(np.isfinite(e), e, np.nan)
    print(f"per joint (all located joints of the people found): {_summary(located[~np.isnan(located)])}")
    for i, name in enumerate(JOINTS):
        col = located[:, i]
        nulls = int(np.isinf(e[:, i]).sum())
        print(f"  {name:15s} {_summary(col[~np.isnan(col)])}" + (f", {nulls} labelled but null" if nulls else ""))
    # hidden-joint flags
    flagged_hidden = hidden = flagged_seen = seen = 0
    for r in rows:
        if r["person"].set not in OCCLUSION_SETS or r["figure"] is None:
            continue
        conf = np.array([r["figure"]["confidence"][n] for n in JOINTS])
        lab = r["person"].labelled
        low = conf < 0.5
        hidden += int((lab & r["person"].hidden).sum())
        flagged_hidden += int((lab & r["person"].hidden & low).sum())
        seen += int((lab & ~r["person"].hidden).sum())
        flagged_seen += int((lab & ~r["person"].hidden & low).sum())
    print(f"hidden-joint flags (confidence < 0.5 or null) on {', '.join(OCCLUSION_SETS)}: "
          f"{flagged_hidden}/{hidden} occluded joints flagged, {flagged_seen}/{seen} visible joints flagged")
    if any("k" in r for r in found):
        print("root direction, detector's (3D landmarks) vs the project's auto on the labels, per person found:")
        print("  " + ", ".join(f"{r['person'].label.split('#')[0].split('/')[-1][:12]}#{r['person'].label.split('#')[1]}"
                               f" {r['k'][0]}/{r['k'][1]}" for r in found if "k" in r))
    s = np.array([r["seconds"] for r in rows]) * 1000
    looks = np.array([r["looks"] for r in rows])
    print(f"time per image: with the box mean {s[:, 0].mean():.0f} ms (median {np.median(s[:, 0]):.0f}), "
          f"on the photo mean {s[:, 1].mean():.0f} ms (n={len(s)}); import and model load {import_s:.1f} s")
    print(f"looks at the box per person: mean {looks.mean():.1f}, median {np.median(looks):.0f}, "
          f"one look for {(looks == 1).sum()}/{len(looks)}")
    if listed:
        print("per person: found with the box, mean error, looks")
        for r in rows:
            print(f"  {'found ' if r['box'][0] else 'MISSED'} {100 * r['box'][1]:5.1f}%  {r['looks']}  {r['person'].label}")
    a = np.array([r["angles"] for r in found if "angles" in r])
    failed = [r for r in found if "failed" in r]
    if len(a):
        print(f"end to end on {len(a)} people found ({len(failed)} not reconstructed), mean segment angle:")
        print(f"  detected vs labelled markers (labels' root direction auto):        {np.nanmean(a[:, 0]):.1f} deg "
              f"(median {np.nanmedian(a[:, 0]):.1f})")
        print(f"  detected vs labelled markers (the detector's root direction both): {np.nanmean(a[:, 1]):.1f} deg "
              f"(median {np.nanmedian(a[:, 1]):.1f})")
        print(f"  the same, the detected markers' confidence left out (all 1):       {np.nanmean(a[:, 4]):.1f} deg "
              f"(median {np.nanmedian(a[:, 4]):.1f})")
        print(f"  the same, the detector's 3D left out (no detector_joints3d):     {np.nanmean(a[:, 5]):.1f} deg "
              f"(median {np.nanmedian(a[:, 5]):.1f})")
        print(f"  from detected markers vs MediaPipe's own 3D:                      {np.nanmean(a[:, 2]):.1f} deg")
        print(f"  the same, the detector's 3D left out:                             {np.nanmean(a[:, 6]):.1f} deg")
        print(f"  from labelled markers (auto) vs MediaPipe's own 3D:               {np.nanmean(a[:, 3]):.1f} deg")
    signs = np.array([[*r["signs"][0], *r["signs"][1]] for r in found if "signs" in r]).sum(axis=0)
    if len(a) and signs.size:
        print(f"  depth signs agreeing with MediaPipe's 3D (its segments leaning > 10%): from detected markers "
              f"{signs[0]}/{signs[1]}, from labelled markers (auto) {signs[2]}/{signs[3]}")
    for r in failed:
        print(f"  not reconstructed: {r['person'].label}: {r['failed']}")


def evaluate_renders(folder):
    """The demo's sample scenes: their figure's markers stand for the labels."""
    folder = Path(folder)
    names = sorted(p.name.removesuffix(".figure.json") for p in folder.glob("*.figure.json"))
    with detect.native_logs_silenced():
        detector = detect.load_detector()
        box_found = whole_found = 0
        for name in names:
            data = json.loads((folder / f"{name}.figure.json").read_text())
            points = np.array([p if p is not None else (np.nan, np.nan) for p in
                               (data["joints"][n] for n in JOINTS)], dtype=np.float64)
            person = Person("renders", name, folder / f"{name}.png", 0, 0, points, np.zeros(len(JOINTS), bool),
                            points[~np.isnan(points[:, 0])])
            rgb = detector.read_image(person.image)
            found_box = match(person, detect_person(detector, rgb, person.image, person.box())[0])
            found_whole = match(person, detect_person(detector, rgb, person.image, None)[0])
            box_found += found_box[0]
            whole_found += found_whole[0]
            print(f"  {name:12s} with the box: {'found' if found_box[0] else 'missed'} "
                  f"({100 * found_box[1]:.1f}%), on the image: {'found' if found_whole[0] else 'missed'}")
        detector.close()
    print(f"demo renders found: {box_found}/{len(names)} with the box, {whole_found}/{len(names)} on the image")


def write_sheet(folder: Path, person: Person, rgb, detected: dict, mine, labelled):
    """The photo with the detected (full) and labelled (faint) markers, and the two reconstructions."""
    from sample_scenes import sheet as S
    folder.mkdir(parents=True, exist_ok=True)
    links = [(a, b) for _, a, b in SEGMENTS]
    photo = rgb.astype(np.float64) / 255.0
    scale = max(1, int(np.ceil(360 / max(photo.shape[:2]))))
    photo = np.repeat(np.repeat(photo, scale, axis=0), scale, axis=1)
    shown = {n: np.array(p) * scale for n, p in detected["joints"].items() if p is not None}
    truth = {n: p * scale for n, p in zip(JOINTS, person.points) if not np.isnan(p[0])}
    S.skeleton(photo, truth, links, alpha=0.6, colours=(1.0, 1.0, 1.0))
    S.skeleton(photo, shown, links)
    panels = [S.panel(photo, "detected (white: labels)")]
    for title, result in (("side: from detected", mine), ("side: from labelled", labelled)):
        if not isinstance(result, str):
            panels.append(S.panel(_side_view(S, result.joints3d, links, photo.shape[0]), title))
    S.write_png(folder / f"{person.label.replace('/', '_').replace('#', '_')}.png",
                S.sheet(panels, [person.label]))


def _side_view(S, joints3d, links, size):
    """The reconstruction seen from the image's right (the camera to the left), on a blank panel."""
    img = np.ones((size, size, 3)) * np.array(S.PAPER)
    xy = joints3d[:, [2, 1]] * (1, -1)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    s = 0.8 * size / max(hi - lo)
    pts = {n: (p - (lo + hi) / 2) * s + size / 2 for n, p in zip(JOINTS, xy)}
    S.skeleton(img, pts, links)
    return img


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("photos", help="the labelled photos (../shared/data/photos)")
    parser.add_argument("--renders", help="a folder of the demo's sample scenes (out/samples)")
    parser.add_argument("--sheets", help="write a contact sheet per person found into this folder")
    parser.add_argument("--half", choices=("dev", "test"), help="one half only (tune on dev)")
    parser.add_argument("--quick", action="store_true", help="no end-to-end reconstructions")
    parser.add_argument("--list", action="store_true", help="each person: found, error, looks (the misses)")
    args = parser.parse_args(argv)
    evaluate_photos(args.photos, args.sheets, (args.half,) if args.half else ("dev", "test"), args.quick, args.list)
    if args.renders:
        evaluate_renders(args.renders)


if __name__ == "__main__":
    main()
