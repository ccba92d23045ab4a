"""Motion-capture input: the BVH reader, forward kinematics, the joint mapping
to the body model, the unit guess and the person's height (CONTRACT §5, §7).

BVH conventions used here (the Biovision format as most exporters write it):

- Angles are degrees. A joint's rotation channels are applied in the order they
  are listed, as intrinsic rotations: CHANNELS ... Zrotation Yrotation Xrotation
  means R = Rz @ Ry @ Rx.
- A point of a joint's frame maps to its parent's frame as
  p_parent = R_joint @ p_local + OFFSET (+ the joint's position channels, if it
  has any; they are added to OFFSET, which is the usual zero for a root).
- End Sites are kept as joints named "<parent>_end" with no channels, so that
  a `--map` may name them.

Everything is plain numpy and vectorised over frames: forward kinematics loops
over the joints only, so 100k frames take about a second (see
`forward_kinematics`).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .body import JOINTS, PERSON_HEIGHT
from .errors import BadInput

# The 14 contract joints plus the skull base, in this order wherever an array
# of "rest15" positions is passed around (skeleton_height, Clip.rest).
HEIGHT_JOINTS = JOINTS + ("head",)

_AXES = "XYZ"


# ====================================================================== parsing

@dataclass
class Bvh:
    """A parsed BVH file. Joints are in depth-first file order (parents first)."""

    names: list[str]              # End Sites included, named "<parent>_end"
    parents: np.ndarray           # (J,) int, -1 for a root
    offsets: np.ndarray           # (J, 3) float64, in file units
    channels: list[tuple[str, ...]]   # per joint, in file order, e.g. ("Zrotation", ...)
    position_columns: np.ndarray  # (J, 3) motion column of X/Y/Z position, -1 when absent
    rotation_columns: np.ndarray  # (J, 3) motion column of X/Y/Z rotation, -1 when absent
    rotation_order: list[str]     # per joint, e.g. "ZYX": R = Rz @ Ry @ Rx ("" = none)
    frame_time: float             # seconds
    motion: np.ndarray            # (F, C) float64, degrees and file units

    @property
    def n_frames(self) -> int:
        return int(self.motion.shape[0])

    def index(self, name: str) -> int:
        return self.names.index(name)


def read_bvh(path) -> Bvh:
    """Read and parse a BVH file; any problem with the file is BadInput(path, ...)."""
    path = Path(path)
    if path.exists() and not path.is_dir() and not path.is_file():
        raise BadInput(path, "not a regular file (a FIFO or a device?): cannot read it as BVH")
    try:
        # utf-8-sig drops a byte-order mark; undecodable bytes only matter in
        # joint names, so they must not stop the reading.
        text = path.read_text(encoding="utf-8-sig", errors="replace")
    except FileNotFoundError:
        raise BadInput(path, "no such file") from None
    except IsADirectoryError:
        raise BadInput(path, "is a folder, not a BVH file") from None
    except OSError as e:
        raise BadInput(path, f"cannot read the file ({e.strerror or e})") from None
    return parse_bvh(text, str(path))


_MOTION_LINE = re.compile(r"^[ \t]*MOTION[ \t]*\r?$", re.MULTILINE)


def parse_bvh(text: str, where: str) -> Bvh:
    """Parse the text of a BVH file. Malformed input -> BadInput(where, "line N: ...")."""
    if text.startswith("\ufeff"):
        text = text[1:]
    if not text or text.isspace():
        raise BadInput(where, "empty file (expected a BVH file starting with HIERARCHY)")
    m = _MOTION_LINE.search(text)
    header = text[: m.start()] if m else text
    skeleton = _parse_hierarchy(header.splitlines(), where, has_motion=m is not None)
    motion_line = header.count("\n") + 1           # 1-based line number of MOTION
    frame_time, motion = _parse_motion(text, m.end(), motion_line, skeleton["n_channels"], where)

    return Bvh(names=skeleton["names"], parents=np.array(skeleton["parents"], dtype=np.int64),
               offsets=np.array(skeleton["offsets"], dtype=np.float64).reshape(-1, 3),
               channels=skeleton["channels"], position_columns=skeleton["pos_cols"],
               rotation_columns=skeleton["rot_cols"], rotation_order=skeleton["rot_order"],
               frame_time=frame_time, motion=motion)


def _parse_hierarchy(lines: list[str], where: str, has_motion: bool) -> dict:
    """The HIERARCHY section, line by line, with an explicit stack of open joints
    (no recursion, so a deeply nested file cannot overflow Python's stack)."""
    names, parents, offsets, channels = [], [], [], []
    has_offset, is_end = [], []
    stack: list[int] = []          # joints whose "{" is open
    awaiting_brace = None          # joint declared, its "{" not seen yet
    seen_root = False
    lineno = 0

    def fail(problem):
        raise BadInput(where, f"line {lineno}: {problem}")

    def number(token):
        try:
            v = float(token)
        except ValueError:
            fail(f"not a number: {token!r}")
        if not math.isfinite(v):
            fail(f"not a finite number: {token!r}")
        return v

    def declare(name, end_site):
        nonlocal awaiting_brace
        if awaiting_brace is not None:
            fail(f"expected '{{' after {names[awaiting_brace]}")
        if stack and is_end[stack[-1]]:
            fail("an End Site cannot have children")
        names.append(name)
        parents.append(stack[-1] if stack else -1)
        offsets.append((0.0, 0.0, 0.0))
        channels.append(())
        has_offset.append(False)
        is_end.append(end_site)
        awaiting_brace = len(names) - 1

    first = True
    for lineno, line in enumerate(lines, start=1):
        tokens = line.split()
        if not tokens:
            continue
        key = tokens[0]
        if first:
            if key != "HIERARCHY":
                fail(f"expected HIERARCHY, found {key!r}")
            first = False
            continue
        # "JOINT Name {" on one line is accepted too
        brace_after = len(tokens) > 1 and tokens[-1] == "{" and key in ("ROOT", "JOINT", "End")
        if brace_after:
            tokens = tokens[:-1]
        if key == "ROOT" or key == "JOINT":
            if len(tokens) < 2:
                fail(f"{key} without a name")
            if key == "ROOT" and stack:
                fail("ROOT inside another joint (missing '}'?)")
            if key == "JOINT" and not stack:
                fail("JOINT outside of any ROOT" if not seen_root else "JOINT after the hierarchy was closed (extra '}'?)")
            seen_root = True
            declare(" ".join(tokens[1:]), False)     # names may contain spaces
        elif key == "End":
            if len(tokens) != 2 or tokens[1] != "Site":
                fail(f"expected 'End Site', found {line.strip()!r}")
            if not stack:
                fail("End Site outside of any joint")
            declare(names[stack[-1]] + "_end", True)
        elif all(t in ("{", "}") for t in tokens):
            for t in tokens:
                if t == "{":
                    if awaiting_brace is None:
                        fail("unexpected '{'")
                    stack.append(awaiting_brace)
                    awaiting_brace = None
                else:
                    if awaiting_brace is not None:
                        fail(f"expected '{{' after {names[awaiting_brace]}")
                    if not stack:
                        fail("unexpected '}' (more '}' than '{')")
                    j = stack.pop()
                    if not has_offset[j]:
                        fail(f"{names[j]} has no OFFSET")
            brace_after = False
        elif key == "OFFSET":
            j = _current(stack, awaiting_brace, fail, "OFFSET")
            if has_offset[j]:
                fail(f"second OFFSET in {names[j]}")
            if len(tokens) != 4:
                fail(f"OFFSET needs 3 numbers, found {len(tokens) - 1}")
            offsets[j] = tuple(number(t) for t in tokens[1:])
            has_offset[j] = True
        elif key == "CHANNELS":
            j = _current(stack, awaiting_brace, fail, "CHANNELS")
            if is_end[j]:
                fail("an End Site cannot have CHANNELS")
            if channels[j]:
                fail(f"second CHANNELS in {names[j]}")
            if len(tokens) < 2 or not tokens[1].isdecimal():
                fail(f"CHANNELS needs a count, found {' '.join(tokens[1:2]) or 'nothing'!r}")
            n, listed = int(tokens[1]), tokens[2:]
            if n != len(listed):
                fail(f"CHANNELS says {n} but lists {len(listed)}")
            canonical = []
            for c in listed:
                kind = _channel_kind(c)
                if kind is None:
                    fail(f"unknown channel {c}")
                if kind in canonical:
                    fail(f"channel {c} listed twice")
                canonical.append(kind)
            channels[j] = tuple(canonical)
        else:
            fail(f"unexpected {key!r} in HIERARCHY")
        if brace_after:
            stack.append(awaiting_brace)
            awaiting_brace = None

    lineno = len(lines) + 1
    if first:
        fail("expected HIERARCHY")
    if stack or awaiting_brace is not None:
        if has_motion:
            fail("MOTION before the hierarchy is closed (missing '}')")
        raise BadInput(where, "unexpected end of file in HIERARCHY")
    if not names:
        fail("no ROOT in HIERARCHY")
    if not has_motion:
        raise BadInput(where, "unexpected end of file: no MOTION section")

    # Channel layout: motion columns are numbered over the joints in file order.
    J = len(names)
    pos_cols = np.full((J, 3), -1, dtype=np.int64)
    rot_cols = np.full((J, 3), -1, dtype=np.int64)
    rot_order, col = [], 0
    for j, chans in enumerate(channels):
        order = ""
        for c in chans:
            axis = _AXES.index(c[0])
            if c.endswith("position"):
                pos_cols[j, axis] = col
            else:
                rot_cols[j, axis] = col
                order += c[0]
            col += 1
        rot_order.append(order)
    return dict(names=names, parents=parents, offsets=offsets, channels=channels,
                pos_cols=pos_cols, rot_cols=rot_cols, rot_order=rot_order, n_channels=col)


def _current(stack, awaiting_brace, fail, what):
    if awaiting_brace is not None:
        fail(f"expected '{{' before {what}")
    if not stack:
        fail(f"{what} outside of any joint")
    return stack[-1]


def _channel_kind(name: str):
    """'Xrotation' -> 'Xrotation' (any letter case accepted), None if unknown."""
    low = name.lower()
    if len(low) == 9 and low[0] in "xyz" and low[1:] in ("rotation", "position"):
        return low[0].upper() + low[1:]
    return None


def _parse_motion(text: str, pos: int, motion_line: int, n_channels: int, where: str):
    """From text[pos:], the rest of the MOTION line: 'Frames: N', 'Frame Time: t',
    then N rows of n_channels numbers. Returns (frame_time, motion)."""
    lineno, fields = motion_line - 1, []
    # Read the Frames and Frame Time lines without splitting the (large) data block.
    while len(fields) < 3:                       # the MOTION line's rest, Frames, Frame Time
        if pos >= len(text):
            raise BadInput(where, f"line {lineno + 1}: unexpected end of file in MOTION "
                                  f"(expected {'Frame Time' if len(fields) == 2 else 'Frames'}:)")
        nl = text.find("\n", pos)
        nl = len(text) if nl < 0 else nl
        line, pos = text[pos:nl], nl + 1
        lineno += 1
        if line.strip() or not fields:
            fields.append((lineno, line))
    (l1, frames_line), (l2, time_line) = fields[1:]
    key, _, value = frames_line.partition(":")
    if key.strip() != "Frames":
        raise BadInput(where, f"line {l1}: expected 'Frames:', found {frames_line.strip()!r}")
    try:
        n_frames = int(value)
    except ValueError:
        raise BadInput(where, f"line {l1}: Frames is not a whole number: {value.strip()!r}") from None
    if n_frames < 0:
        raise BadInput(where, f"line {l1}: Frames is negative ({n_frames})")
    key, _, value = time_line.partition(":")
    if " ".join(key.split()) != "Frame Time":
        raise BadInput(where, f"line {l2}: expected 'Frame Time:', found {time_line.strip()!r}")
    try:
        frame_time = float(value)
    except ValueError:
        raise BadInput(where, f"line {l2}: Frame Time is not a number: {value.strip()!r}") from None
    if not (math.isfinite(frame_time) and frame_time > 0):
        raise BadInput(where, f"line {l2}: Frame Time must be positive, found {value.strip()}")

    block = text[pos:]
    # np.fromstring is a C parser, about 3x faster than float() over str.split();
    # it only warns where it stops early, so that warning is made an error and
    # the slow path below then finds the offending line for the message.
    values = None
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        try:
            values = np.fromstring(block, dtype=np.float64, sep=" ")
        except (DeprecationWarning, ValueError):
            pass
    if values is None or values.size != n_frames * n_channels or not np.isfinite(values).all() \
            or _count_rows(block, values.size) != n_frames:
        values = _slow_motion(block, l2 + 1, n_frames, n_channels, where)
    return frame_time, values.reshape(n_frames, n_channels)


def _count_rows(block: str, n_values: int) -> int:
    """Lines of the data block, without copying it (trailing blank lines do not count)."""
    if n_values == 0:
        return 0
    end = block[-4096:]
    trailing = end[len(end.rstrip()):]
    return block.count("\n") + 1 - trailing.count("\n")


def _slow_motion(block: str, first_line: int, n_frames: int, n_channels: int, where: str) -> np.ndarray:
    """The MOTION data parsed line by line: only for files the fast path refused,
    to name the line at fault (or to accept, say, blank lines between rows)."""
    rows = []
    for lineno, line in enumerate(block.splitlines(), start=first_line):
        tokens = line.split()
        if not tokens:
            continue
        row = []
        for t in tokens:
            try:
                v = float(t)
            except ValueError:
                raise BadInput(where, f"line {lineno}: not a number: {t!r}") from None
            if not math.isfinite(v):
                raise BadInput(where, f"line {lineno}: not a finite number: {t!r}")
            row.append(v)
        if len(row) != n_channels:
            raise BadInput(where, f"line {lineno}: frame {len(rows) + 1} has {len(row)} values, "
                                  f"expected {n_channels}")
        rows.append(row)
    if len(rows) != n_frames:
        hint = " (truncated file?)" if len(rows) < n_frames else ""
        raise BadInput(where, f"MOTION has {len(rows)} frames of {n_channels} values, "
                              f"expected {n_frames}{hint}")
    return np.array(rows, dtype=np.float64).reshape(n_frames, n_channels)


# ====================================================================== forward kinematics

# A world rotation is kept as its three columns, an array (3, F, 3): cols[a] is
# where the joint's local axis a points in the world, per frame. Turning it by
# a rotation about local axis a (R @ R_a) only mixes the other two columns, which
# is a few multiplications of (F, 3) arrays instead of a batched matrix product.
_IDENTITY = np.eye(3)[:, None, :]      # (3, 1, 3): broadcasts over frames


def _turn(cols: np.ndarray, axis: int, degrees: np.ndarray) -> np.ndarray:
    """cols of R -> cols of R @ R_axis(degrees), for (F,) angles (right-handed)."""
    a = np.radians(degrees)[:, None]
    c, s = np.cos(a), np.sin(a)
    j, k = (axis + 1) % 3, (axis + 2) % 3
    out = np.empty((3, len(a), 3))
    out[axis] = cols[axis]
    out[j] = c * cols[j] + s * cols[k]
    out[k] = c * cols[k] - s * cols[j]
    return out


def _needed_joints(parents: np.ndarray, wanted) -> np.ndarray:
    """The wanted joints and all their ancestors (as a boolean mask)."""
    need = np.zeros(len(parents), dtype=bool)
    for j in wanted:
        while j >= 0 and not need[j]:
            need[j] = True
            j = parents[j]
    return need


def forward_kinematics(bvh: Bvh, frames=None, joints=None) -> np.ndarray:
    """World positions (F, J, 3) in file units, of all frames or of `frames`
    (any numpy index into the frames).

    `joints` (a list of joint indices) limits the work to those joints and their
    ancestors and returns (F, len(joints), 3) in that order: a CC rig has some
    100 joints, of which the body model needs 15.

    Vectorised over frames; the loop runs over the joints. Each joint's world
    rotation is kept only until its last child is done. 100k frames of a
    31-joint skeleton take about 0.7 s here.
    """
    motion = bvh.motion if frames is None else bvh.motion[frames]
    if motion.ndim == 1:                        # a single frame index
        motion = motion[None, :]
    wanted = list(range(len(bvh.names))) if joints is None else [int(j) for j in joints]
    out = np.empty((motion.shape[0], len(wanted), 3))
    # Blocks of frames, each done at once: the temporaries of a block stay in
    # the CPU cache, which makes 100k frames twice as fast as one big block.
    for start in range(0, motion.shape[0], _BLOCK):
        out[start:start + _BLOCK] = _fk(bvh, motion[start:start + _BLOCK], wanted)
    return out


_BLOCK = 4096


def rest_positions(bvh: Bvh) -> np.ndarray:
    """(J, 3) positions with every channel zero (the skeleton's rest pose)."""
    return _fk(bvh, np.zeros((1, bvh.motion.shape[1])), range(len(bvh.names)))[0]


def _fk(bvh: Bvh, motion: np.ndarray, wanted) -> np.ndarray:
    """Positions (F, len(wanted), 3) of the joints `wanted` for the rows of `motion`."""
    parents = bvh.parents
    J, F = len(parents), motion.shape[0]
    need = _needed_joints(parents, wanted)
    pending = np.zeros(J, dtype=np.int64)      # needed children not yet done
    for j in range(J):
        if need[j] and parents[j] >= 0:
            pending[parents[j]] += 1

    world: dict[int, np.ndarray] = {}          # (F, 3) positions of the needed joints
    rot: dict[int, np.ndarray] = {}            # world rotations still needed by children
    for j in np.flatnonzero(need):
        p = parents[j]
        local = np.broadcast_to(bvh.offsets[j], (F, 3)).copy()
        for axis in range(3):
            col = bvh.position_columns[j, axis]
            if col >= 0:
                local[:, axis] += motion[:, col]
        cols = _IDENTITY
        if p >= 0:
            cols = rot[p]
            # R_parent @ local, then the parent's position
            world[j] = world[p] + cols[0] * local[:, :1] + cols[1] * local[:, 1:2] + cols[2] * local[:, 2:]
            pending[p] -= 1
            if pending[p] == 0:
                del rot[p]
        else:
            world[j] = local
        if pending[j] > 0:                      # only joints with children need a rotation
            for letter in bvh.rotation_order[j]:
                axis = _AXES.index(letter)
                cols = _turn(cols, axis, motion[:, bvh.rotation_columns[j, axis]])
            rot[j] = cols
    out = np.empty((F, len(wanted), 3))
    for i, j in enumerate(wanted):
        out[:, i] = world[j]
    return out


# ====================================================================== joint mapping

# Candidate base names for each joint, most specific first. A file joint's
# base name is its name with namespaces, rig prefixes and the side marker
# removed, lower-cased, without separators (see _side_and_base). Limb joints
# must carry a side, the trunk joints must not.
#   CMU/cgspeed & Mixamo: Hips Neck Head LeftArm LeftForeArm LeftHand LeftUpLeg LeftLeg LeftFoot
#   Rigify: spine spine.004 spine.006 (or neck, head) upper_arm.L forearm.L hand.L thigh.L shin.L foot.L
#   Unreal: pelvis neck_01 head upperarm_l lowerarm_l hand_l thigh_l calf_l foot_l
#   Unity:  Hips Neck Head LeftUpperArm LeftLowerArm LeftHand LeftUpperLeg LeftLowerLeg LeftFoot
#   CC:     CC_Base_Hip CC_Base_NeckTwist01 CC_Base_Head CC_Base_L_Upperarm _Forearm _Hand _Thigh _Calf _Foot
#   Daz:    hip neckLower head lShldrBend lForearmBend lHand lThighBend lShin lFoot
#   Kinect: SpineBase Neck Head ShoulderLeft ElbowLeft WristLeft HipLeft KneeLeft AnkleLeft
# "shoulder" comes last for the shoulder: in CMU, Mixamo, Unity and Rigify a
# "LeftShoulder"/"shoulder.L" is the clavicle, whose head is near the neck.
# The CC rig's "Hip" is the pelvis; its "Pelvis" is a helper just below it.
_CANDIDATES = {
    "pelvis": ("hips", "hip", "pelvis", "spinebase", "spine"),
    "neck": ("neck", "neck01", "necktwist01", "necklower", "spine004", "neck1"),
    "head": ("head", "spine006"),
    "shoulder": ("arm", "upperarm", "uparm", "shldrbend", "shoulder"),
    "elbow": ("elbow", "forearm", "lowerarm", "forearmbend", "lowarm"),
    "wrist": ("wrist", "hand"),
    "hip": ("hip", "upleg", "upperleg", "thigh", "thighbend"),
    "knee": ("knee", "leg", "lowerleg", "shin", "calf", "lowleg"),
    "ankle": ("ankle", "foot"),
}

# Prefixes that name the rig, not the bone (after any "namespace:" is gone).
# VRoid's "J_Bip_L_UpperArm" keeps its side letter; "J_Bip_C_" marks the centre.
_RIG_PREFIX = re.compile(r"^(?:DEF-|ORG-|CC_Base_|mixamorig\d*_|Bip0*1[ _]|J_Bip_(?:C_)?)", re.IGNORECASE)
_SIDE_PATTERNS = (
    re.compile(r"^(left|right)(.*)$", re.IGNORECASE),          # LeftArm, left_arm
    re.compile(r"^(.+?)[ _.\-]?(left|right)$", re.IGNORECASE),  # ShoulderLeft, arm.left
    re.compile(r"^([lr])[ _.\-](.+)$", re.IGNORECASE),          # L_Upperarm, l_thigh
    re.compile(r"^(.+)[ _.\-]([lr])$", re.IGNORECASE),          # upper_arm.L, calf_l
    re.compile(r"^([lLrR])([A-Z].*)$"),                         # lShldrBend, LHipJoint
)


def _side_and_base(name: str):
    """'mixamorig:LeftForeArm' -> ('left', 'forearm'); 'CC_Base_Hip' -> (None, 'hip')."""
    bare = _RIG_PREFIX.sub("", re.split(r"[:|]", name)[-1])   # "ns:" and Maya "a|b" paths
    side = None
    for k, pattern in enumerate(_SIDE_PATTERNS):
        m = pattern.match(bare)
        if m:
            first, second = m.groups()
            marker, rest = (first, second) if k in (0, 2, 4) else (second, first)
            side = "left" if marker[0].lower() == "l" else "right"
            bare = rest
            break
    return side, re.sub(r"[ _.\-]", "", bare).lower()


def map_joints(names, joint_map=None, where="") -> dict[str, int]:
    """Indices of the 14 contract joints (and "head" when found) in `names`.

    Automatic by name (see _CANDIDATES); `joint_map` ({contract name: file
    joint name}, the user's --map) overrides it joint by joint. Helper bones
    (twist, share, IK/FK, MCH-) never match, as their base names are not in
    the table. When several joints have the same base name and side, the
    first in file order wins.
    """
    names = list(names)
    found: dict[tuple, int] = {}
    for i, n in enumerate(names):
        found.setdefault(_side_and_base(n), i)

    result: dict[str, int] = {}
    for joint in HEIGHT_JOINTS:
        side, part = (joint.split("_", 1) if "_" in joint else (None, joint))
        for base in _CANDIDATES[part]:
            if (side, base) in found:
                result[joint] = found[(side, base)]
                break

    if joint_map:
        if not isinstance(joint_map, dict):
            raise BadInput(where, "--map must be a JSON object {\"left_elbow\": \"file joint name\", ...}")
        index = {n: i for i, n in reversed(list(enumerate(names)))}   # first occurrence
        unknown = [k for k in joint_map if k not in HEIGHT_JOINTS]
        if unknown:
            raise BadInput(where, f"--map: unknown joint {', '.join(map(str, unknown))} "
                                  f"(the joints are {', '.join(HEIGHT_JOINTS)})")
        missing = [f"{v} (for {k})" for k, v in joint_map.items() if not isinstance(v, str) or v not in index]
        if missing:
            raise BadInput(where, f"--map names {', '.join(map(str, missing))}, not in the skeleton")
        for k, v in joint_map.items():
            result[k] = index[v]

    unmapped = [j for j in JOINTS if j not in result]
    if unmapped:
        raise BadInput(where, f"cannot map joints {', '.join(unmapped)} to the skeleton (use --map)")
    return result


# ====================================================================== height and units

def skeleton_height(rest15) -> float | np.ndarray:
    """The person's height of CONTRACT §7 from rest positions of the 14 joints + head.

    |head - neck| + |neck - pelvis| + the pelvis's height above the midpoint of
    the hips along the torso + the mean over both legs of |hip - knee| + |knee - ankle|.

    `rest15` is a dict {joint name: (3,)} or an array (..., 15, 3) in
    HEIGHT_JOINTS order (JOINTS then "head"); leading axes give one height each.
    """
    if isinstance(rest15, dict):
        rest15 = np.stack([np.asarray(rest15[n], dtype=np.float64) for n in HEIGHT_JOINTS])
    p = np.asarray(rest15, dtype=np.float64)
    at = {n: p[..., i, :] for i, n in enumerate(HEIGHT_JOINTS)}

    def dist(a, b):
        return np.linalg.norm(at[a] - at[b], axis=-1)

    torso = at["neck"] - at["pelvis"]
    torso_len = np.linalg.norm(torso, axis=-1)
    hip_mid = 0.5 * (at["left_hip"] + at["right_hip"])
    pelvis_above_hips = np.sum((at["pelvis"] - hip_mid) * torso, axis=-1) / np.where(torso_len > 0, torso_len, 1.0)
    legs = 0.5 * sum(dist(f"{s}_hip", f"{s}_knee") + dist(f"{s}_knee", f"{s}_ankle") for s in ("left", "right"))
    h = dist("head", "neck") + torso_len + pelvis_above_hips + legs
    return float(h) if np.ndim(h) == 0 else h



# Common units of BVH files, in metres per unit. "cmu" is the length unit of the
# CMU ASF skeletons (and of cgspeed's BVH conversion of them): the CMU FAQ
# gives 1 unit = (1 / 0.45) inch = 0.0564 m.
UNITS = {
    "m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001,
    "in": 0.0254, "ft": 0.3048, "cmu": 0.0254 / 0.45,
}
_GUESSABLE = ("m", "dm", "cm", "mm", "in", "cmu")   # feet are too rare to guess


def guess_unit(rest_height: float) -> float:
    """Metres per file unit, from a skeleton's height in file units.

    The rule: among m, dm, cm, mm, inches and CMU units, the one that makes the
    height closest to 1.7 m on a log scale, when that is within a factor 1.5 of
    1.7 m (1.13 m .. 2.55 m); otherwise none of them is plausible and the unit
    scales the skeleton to exactly 1.7 m.
    """
    h = float(rest_height)
    if not (math.isfinite(h) and h > 0):
        raise BadInput("skeleton", f"cannot guess the unit of a skeleton of height {h:g} (use --unit)")
    best = min(_GUESSABLE, key=lambda u: abs(math.log(h * UNITS[u] / PERSON_HEIGHT)))
    if abs(math.log(h * UNITS[best] / PERSON_HEIGHT)) <= math.log(1.5):
        return UNITS[best]
    return PERSON_HEIGHT / h


def parse_unit(unit) -> float:
    """--unit: a name of UNITS ("m", "cm", "mm", "in", "ft", ...) or metres per unit."""
    if isinstance(unit, str):
        key = unit.strip().lower()
        key = {"inch": "in", "inches": "in", "feet": "ft", "foot": "ft"}.get(key, key)
        if key in UNITS:
            return UNITS[key]
        try:
            unit = float(key)
        except ValueError:
            raise BadInput("--unit", f"unknown unit {unit!r} (use {', '.join(UNITS)} "
                                     f"or a number of metres per unit)") from None
    try:
        value = float(unit)
    except (TypeError, ValueError):
        raise BadInput("--unit", f"not a unit: {unit!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise BadInput("--unit", f"the unit must be a positive number of metres, not {unit!r}")
    return value


# ====================================================================== clips

@dataclass
class Clip:
    """One BVH file's postures in the body model, in metres, Y up, as in the file's world."""

    source: str            # file name, e.g. "007_01.bvh"
    frames: np.ndarray     # (F,) original frame numbers: 0, step, 2 step, ...
    joints: np.ndarray     # (F, 14, 3) float64 metres, core.body.JOINTS order
    head: np.ndarray | None  # (F, 3) the skull base, None when the skeleton has no head joint
    unit: float            # metres per file unit used
    rest: np.ndarray       # (15, 3) metres, rest pose of HEIGHT_JOINTS (head row NaN when missing)
    path: str = ""         # the file as given, for messages
    frame_time: float = 0.0  # seconds between original frames

    @property
    def height(self) -> float:
        """The person's height (CONTRACT §7) in metres, from the rest pose."""
        if self.head is None:
            raise BadInput(self.path or self.source,
                           "no head joint, which the person's height needs (add \"head\" to --map)")
        return skeleton_height(self.rest)


MAX_STEP = 10**9


def load_clip(path, joint_map=None, unit=None, step=1) -> Clip:
    """Read a BVH file into a Clip: the 14 joints (and head) of every step-th frame."""
    if isinstance(step, bool) or not isinstance(step, (int, np.integer)) or not 1 <= step <= MAX_STEP:
        raise BadInput("--step", f"the step must be a whole number from 1 to {MAX_STEP}, not {step!r}")
    path = Path(path)
    bvh = read_bvh(path)
    where = str(path)
    mapping = map_joints(bvh.names, joint_map, where)
    has_head = "head" in mapping
    order = [mapping[n] for n in JOINTS] + ([mapping["head"]] if has_head else [])

    rest = rest_positions(bvh)[order]
    if not has_head:
        rest = np.vstack([rest, np.full((1, 3), np.nan)])
    if unit is None:
        # Without a head the unit guess uses the height less the neck-to-head
        # term: a few percent lower, far less than the steps between units.
        h = skeleton_height(rest if has_head else np.vstack([rest[:-1], rest[JOINTS.index("neck")]]))
        if not (math.isfinite(h) and h > 0):
            raise BadInput(where, f"the rest pose has no usable height ({h:g} units), "
                                  "so the unit cannot be guessed (use --unit)")
        scale = guess_unit(h)
    else:
        scale = parse_unit(unit)

    frames = np.arange(0, bvh.n_frames, step)
    world = forward_kinematics(bvh, frames, order) * scale
    return Clip(source=path.name, frames=frames, joints=world[:, :14].copy(),
                head=world[:, 14].copy() if has_head else None, unit=scale,
                rest=rest * scale, path=where, frame_time=bvh.frame_time)


def iter_bvh_files(paths) -> list[Path]:
    """The BVH files named by `paths`: files as given, folders searched
    recursively for *.bvh (any letter case), each folder's files sorted."""
    if isinstance(paths, (str, Path)):
        paths = [paths]
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out.extend(sorted(f for f in p.rglob("*") if f.suffix.lower() == ".bvh" and f.is_file()))
        elif p.exists():
            out.append(p)
        else:
            raise BadInput(p, "no such file or folder")
    return out
