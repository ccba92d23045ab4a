"""The environmental constraint: feet on the floor (paper Sec. 3.2.2, Fig. 9).

One floor rule, floor_targets, serves the core's feet option (feet_on_floor)
and the Blender add-on's IK button. It works in any frame: the camera frame by
default (up = +Y, the camera toward +Z), or world space with the camera's up
and view passed in. Two rules:

floor="fulcrum", the paper's: Step 1 projects both ankles and the root on the
floor plane; the ankle nearer the projected root is the floor fulcrum and the
floor is the plane through it. Step 2 moves the other leg by inverse
kinematics so its ankle touches the floor while the hip holds fixed. The
paper cites Tolani et al.'s analytic IK [30]; for a two-bone leg with the
foot's horizontal position kept it reduces to the law of cosines in the plane
the knee already bends in. Both feet always go to the floor.

floor="contact", Posture's (beyond the paper):
- contact: a foot touches the floor when its ankle is within CONTACT (a share
  of the leg's length) of the lowest ankle and, where the image's pixel size
  is known, reaches the floor moving at most MAX_SHIFT_PX in the image (the
  lowest foot always touches it); a raised foot (a kick, an arabesque, a
  swinging leg) stays where it is;
- the floor is the mean height of the contact ankles, raised where a contact
  leg could not reach it straight, so a person standing straight is never
  refused: the floor is where the feet are, never below a straight leg's reach;
- each contact ankle goes to the point of the floor, within its leg's reach,
  that moves it least in the image: along the camera's ray where the floor
  tilts against it, otherwise straight up or down (the image is trusted
  1 / DEPTH_DOUBT times more than the reconstruction's depth);
- the knee keeps the plane it bends in where that is within the joint limits
  (core.limits), else it turns to the nearest knee position that is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import JOINT_INDEX as J
from .limits import body_frame, segment_within_limits

SIDES = ("left", "right")
FLOORS = ("contact", "fulcrum")
CONTACT = 0.1          # contact: an ankle at most this share of the leg's length above the lowest ankle ...
MAX_SHIFT_PX = 10.0    # ... that reaches the floor moving at most this far in the image
DEPTH_DOUBT = 0.1      # image position error / depth error of a reconstructed ankle (a weight, not a unit)
_KNEE_TURNS = 360      # knee positions tried around the hip-ankle axis where the bend plane breaks a limit
_EPS = 1e-9


@dataclass(frozen=True)
class LegTarget:
    """Where one leg in contact goes: its ankle on the floor, its knee, and a pole for an IK
    solver (a point off the knee, away from the hip-ankle axis: the knee bends toward it)."""
    ankle: np.ndarray
    knee: np.ndarray
    pole: np.ndarray
    within_limits: bool      # the leg at (knee, ankle) passes core.limits (hip and knee)


@dataclass(frozen=True)
class FloorTargets:
    height: float            # the floor: the plane dot(p, up) = height
    up: np.ndarray           # its normal (unit)
    legs: dict               # side -> LegTarget, for the feet in contact only
    fulcrum: str | None      # the paper's floor fulcrum (floor="fulcrum"), else None

    @property
    def contact(self) -> tuple:
        return tuple(s for s in SIDES if s in self.legs)

    @property
    def raised(self) -> tuple:
        return tuple(s for s in SIDES if s not in self.legs)


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / max(float(np.linalg.norm(v)), _EPS)


def _leg(joints, side):
    return (joints[J[f"{side}_{n}"]] for n in ("hip", "knee", "ankle"))


def leg_length(joints: np.ndarray, side: str) -> float:
    hip, knee, ankle = _leg(joints, side)
    return float(np.linalg.norm(knee - hip) + np.linalg.norm(ankle - knee))


def fulcrum_side(joints: np.ndarray, up=(0.0, 1.0, 0.0)) -> str:
    """The side whose ankle is nearer the root on the floor plane (Step 1)."""
    up = _unit(up)

    def on_floor(p):
        return p - np.dot(p, up) * up
    root = on_floor(joints[J["pelvis"]])
    near = {s: np.linalg.norm(on_floor(joints[J[f"{s}_ankle"]]) - root) for s in SIDES}
    return min(near, key=near.get)


def two_bone_ik(hip, knee, ankle, target, bend_hint):
    """New knee and ankle for a two-bone chain with the hip fixed, reaching for `target`.

    The knee stays in the plane spanned by the hip-target line and the knee's
    current offset from it; where the leg is straight that offset is zero and
    `bend_hint` (the direction the knee points, e.g. forward) is used instead.
    An unreachable target is approached along the hip-target line.
    """
    knees, reached = _knee_circle(hip, knee, target, np.linalg.norm(knee - hip), np.linalg.norm(ankle - knee),
                                  bend_hint, turns=1)
    return knees[0], reached


def _lowest_reach(joints, side, up, reach):
    """The lowest height the leg's ankle reaches from the hip without moving across `up`."""
    hip, _, ankle = _leg(joints, side)
    across = (ankle - hip) - np.dot(ankle - hip, up) * up
    return float(np.dot(hip, up)) - float(np.sqrt(max(reach * reach - np.dot(across, across), 0.0)))


def _floor_point(ankle, hip, up, height, reach, view):
    """The point of the floor within `reach` of the hip that moves `ankle` least in the image.

    Minimises |P (p - a)|^2 + DEPTH_DOUBT^2 |p - a|^2 over the floor's disc of
    points reachable from the hip, with P the projection across the line of
    sight `view` (the image displacement); on the disc's rim by the Lagrange
    condition (H + lambda I) x = -q, lambda found by bisection.
    """
    drop = float(np.dot(hip, up)) - height
    centre = hip - drop * up                       # the hip's foot on the floor
    radius = float(np.sqrt(max(reach * reach - drop * drop, 0.0)))
    side = np.eye(3)[int(np.argmin(np.abs(up)))]   # any direction across up: the floor's axes
    e1 = _unit(side - np.dot(side, up) * up)
    e = np.column_stack([e1, np.cross(up, e1)])
    w = np.eye(3) - np.outer(view, view) + DEPTH_DOUBT ** 2 * np.eye(3)
    h = e.T @ w @ e
    q = e.T @ w @ (centre - ankle)

    def solve(lam):
        return -np.linalg.solve(h + lam * np.eye(2), q)
    x = solve(0.0)
    if np.linalg.norm(x) > radius:
        lo, hi = 0.0, float(np.linalg.norm(q)) / max(radius, _EPS)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if np.linalg.norm(solve(mid)) > radius else (lo, mid)
        x = solve(hi)
    return centre + e @ x


def _knee_circle(hip, knee, target, l1, l2, hint, turns=_KNEE_TURNS):
    """Knee positions that put a two-bone leg's ankle on `target` (an unreachable one: as near as
    it reaches along the hip-target line), and that ankle. First the knee in its current bend
    plane (`hint`'s where the leg is straight), then `turns - 1` more around the hip-target axis
    a degree apart (for 360), the least turned first."""
    reach = target - hip
    d = float(np.clip(np.linalg.norm(reach), abs(l1 - l2) + _EPS, l1 + l2))
    axis = _unit(reach)
    along = (l1 * l1 - l2 * l2 + d * d) / (2 * d)        # law of cosines
    rho = float(np.sqrt(max(l1 * l1 - along * along, 0.0)))
    bend = (knee - hip) - np.dot(knee - hip, axis) * axis
    if np.linalg.norm(bend) < 1e-6 * max(l1, _EPS):
        bend = hint - np.dot(hint, axis) * axis
    b1 = _unit(bend)
    b2 = np.cross(axis, b1)
    steps = np.arange(turns)
    steps = np.where(steps <= turns // 2, steps, steps - turns)
    turned = np.radians(steps[np.argsort(np.abs(steps), kind="stable")] * (360.0 / turns))   # 0, +-1, +-2 ...
    offsets = np.cos(turned)[:, None] * b1 + np.sin(turned)[:, None] * b2
    return hip + along * axis + rho * offsets, hip + d * axis


def _limits_ok(joints, side, knees, ankle):
    """(hip within limits, knee within limits) for each candidate knee (n, 3), the ankle at `ankle`."""
    trial = np.repeat(joints[None], len(knees), axis=0)
    trial[:, J[f"{side}_knee"]] = knees
    trial[:, J[f"{side}_ankle"]] = ankle
    return segment_within_limits(trial, f"{side}_upper_leg"), segment_within_limits(trial, f"{side}_lower_leg")


def _pole(hip, knee, ankle, length, hint):
    """A pole target one leg length off the knee, away from the hip-ankle axis (a straight leg:
    toward `hint`, where knees point)."""
    axis = _unit(ankle - hip)
    off = (knee - hip) - np.dot(knee - hip, axis) * axis
    if np.linalg.norm(off) < 1e-6 * length:
        off = hint - np.dot(hint, axis) * axis
    return knee + _unit(off) * length


def _contact_leg(joints, side, up, height, view, eye, forward):
    hip, knee, ankle = _leg(joints, side)
    l1, l2 = float(np.linalg.norm(knee - hip)), float(np.linalg.norm(ankle - knee))
    sight = _unit(view if eye is None else ankle - eye)
    target = _floor_point(ankle, hip, up, height, l1 + l2, sight)
    knees, target = _knee_circle(hip, knee, target, l1, l2, forward)
    hip_ok, knee_ok = _limits_ok(joints, side, knees[:1], target)
    if not (hip_ok[0] and knee_ok[0]):   # the bend plane breaks a limit: try the whole circle
        hip_ok, knee_ok = _limits_ok(joints, side, knees, target)
    ok = hip_ok & knee_ok
    within = bool(ok.any())
    # the least turned knee within limits; where the hip itself breaks them, within the knee's
    knee = knees[int(np.argmax(ok if within else knee_ok))]
    return LegTarget(target, knee, _pole(hip, knee, target, l1 + l2, forward), within)


def _image_shift(ankle, target, view, eye, pixel):
    """How far (in pixels) moving `ankle` to `target` moves it across its line of sight."""
    sight = _unit(view if eye is None else ankle - eye)
    move = target - ankle
    across = float(np.linalg.norm(move - np.dot(move, sight) * sight))
    return across / (pixel if eye is None else pixel * max(float(np.dot(eye - ankle, view)), _EPS))


def floor_targets(joints: np.ndarray, floor: str = "contact", up=(0.0, 1.0, 0.0), view=(0.0, 0.0, 1.0),
                  eye=None, pixel=None, height: float | None = None) -> FloorTargets:
    """The floor, the feet in contact with it, and where each contact leg's ankle and knee go.

    joints: (14, 3) in any frame; up: the floor's normal in that frame (default the camera's up:
    a level camera); view: the direction toward the camera (orthographic: moving a point along it
    keeps its image position); eye: the camera's position for a perspective camera (the line of
    sight then runs from the eye to each ankle); pixel: the size of one image pixel in the
    joints' units (orthographic), or per unit of depth before the eye (perspective: 1 / the
    focal length in pixels); with it, no contact ankle moves more than MAX_SHIFT_PX across its
    line of sight: the higher ankles are left raised instead, highest first. floor: "contact"
    (Posture) or "fulcrum" (the paper): see the module docstring. The hips never move.
    height: the floor's height when it is known (a shot's floor, core.sequence; "contact" only):
    the feet in contact are those within CONTACT of it (or below it), none when both are raised.
    """
    if floor not in FLOORS:
        raise ValueError(f"floor must be one of {FLOORS}, not {floor!r}")
    joints = np.asarray(joints, dtype=np.float64)
    up, view = _unit(up), _unit(view)
    eye = None if eye is None else np.asarray(eye, dtype=np.float64)
    _, _, forward = body_frame(joints, "hip")
    ankle_h = {s: float(np.dot(joints[J[f"{s}_ankle"]], up)) for s in SIDES}
    if floor == "fulcrum":
        fulcrum = fulcrum_side(joints, up)
        height = ankle_h[fulcrum]
        legs = {}
        for s in SIDES:
            hip, knee, ankle = _leg(joints, s)
            if s != fulcrum:
                knee, ankle = two_bone_ik(hip, knee, ankle, ankle - (ankle_h[s] - height) * up, forward)
            ok = all(bool(t[0]) for t in _limits_ok(joints, s, knee[None], ankle))
            legs[s] = LegTarget(ankle, knee, _pole(hip, knee, ankle, leg_length(joints, s), forward), ok)
        return FloorTargets(height, up, legs, fulcrum)
    lengths = {s: leg_length(joints, s) for s in SIDES}
    given = height
    lowest = min(ankle_h.values()) if given is None else given
    contact = sorted((s for s in SIDES if ankle_h[s] - lowest <= CONTACT * lengths[s]), key=ankle_h.get)
    while True:
        # where the contact feet are, but no lower than a contact leg reaches straight below its ankle
        if given is None:
            height = max([float(np.mean([ankle_h[s] for s in contact]))] +
                         [_lowest_reach(joints, s, up, lengths[s]) for s in contact])
        legs = {s: _contact_leg(joints, s, up, height, view, eye, forward) for s in SIDES if s in contact}
        if pixel is None or len(contact) == (0 if given is not None else 1) or all(
                _image_shift(joints[J[f"{s}_ankle"]], leg.ankle, view, eye, pixel) <= MAX_SHIFT_PX
                for s, leg in legs.items()):
            return FloorTargets(height, up, legs, None)
        contact.pop()                     # too far from the floor in the image: the highest is raised


def with_targets(joints: np.ndarray, targets: FloorTargets) -> np.ndarray:
    """The posture with each contact leg's knee and ankle moved to its targets."""
    out = np.array(joints, dtype=np.float64)
    for s, leg in targets.legs.items():
        out[J[f"{s}_knee"]], out[J[f"{s}_ankle"]] = leg.knee, leg.ankle
    return out


def knee_turn(hip, target, knee, wanted) -> float:
    """Signed angle (radians) about the hip-target axis from `knee` to `wanted`: how far an IK
    solver's pole angle is off when it puts the knee at `knee` instead of `wanted`."""
    axis = _unit(np.asarray(target, dtype=np.float64) - hip)
    have, want = (np.asarray(k, dtype=np.float64) - hip for k in (knee, wanted))
    have, want = have - np.dot(have, axis) * axis, want - np.dot(want, axis) * axis
    return float(np.arctan2(np.dot(np.cross(have, want), axis), np.dot(have, want)))


def feet_on_floor(joints: np.ndarray, floor: str = "contact", pixel: float | None = None,
                  height: float | None = None):
    """The core's feet option in the camera frame (a level orthographic camera; pixel: the size
    of one pixel, 1 / the scale s; height: the floor's, when known): (joints, floor height)."""
    targets = floor_targets(joints, floor, pixel=pixel, height=height)
    return with_targets(joints, targets), targets.height

