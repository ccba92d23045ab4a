"""Reconstruct Sequence: a shot's figures through core.sequence.solve_shot, keyed into an Action.

gather() reads and validates the scene (BadInput for anything wrong, nothing changed); ShotSolve
steps core's generator a few frames at a time (a modal operator calls step() on a timer, a script
runs it to the end), and cancelling it drops the generator before anything is written; write() then
poses the armature frame by frame as Reconstruct does (reconstruction.write: the rig takes the
directions, its placement is fitted to that frame's markers) and keys the mapped bones and the
object's placement in bulk (keying.set_channel_keys) into the armature's Action (a new one where it
has none). A frame without markers to place the rig by (skipped, or markers core refuses) or without
a pose from core gets no key: the Action interpolates it. Feet on the floor is core's, for the whole shot (Scene.posture.feet_on_floor).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

from ..core.errors import BadInput
from ..core.reconstruct import Result
from ..core.sequence import SequenceOptions, solve_shot
from . import keying, shot
from . import library as library_mod
from .reconstruction import Plan, options_for, person_lengths, target_armature, write as write_pose
from .rigs import resolve_mapping, rest_joints
from .scene import image_plane

WHERE = "Reconstruct Sequence"


@dataclass
class ShotPlan:
    plan: Plan                  # the armature, its mapping and rest joints, the library (figure: unused)
    frames: list
    figures: list               # a core Figure, or a str, per frame


def gather(context, start=None, end=None) -> ShotPlan:
    scene = context.scene
    ob = target_armature(context)
    mapping = resolve_mapping(ob)
    rest = rest_joints(ob, mapping)
    plane = image_plane(scene)
    frames = shot.shot_frames(scene, start, end)
    figures = shot.shot_figures(scene, frames, plane, person_lengths(ob, mapping))
    lib, label = library_mod.build(scene, context.window_manager)
    return ShotPlan(Plan(ob, mapping, rest, None, plane, lib, label, options_for(scene, plane)), frames, figures)


class ShotSolve:
    """core's solve of a shot, stepped: step() until done, or cancel()."""

    def __init__(self, context, shot_plan: ShotPlan, per_frame=False):
        s = context.scene.posture
        self.shot = shot_plan
        self.done, self.total = 0, len(shot_plan.frames)
        self.outcomes = None
        self._steps = solve_shot(shot_plan.figures, shot_plan.plan.library, top_k=s.top_k,
                                 feet_on_floor=bool(s.feet_on_floor), options=shot_plan.plan.options,
                                 sequence=SequenceOptions(per_frame=per_frame))

    @property
    def finished(self):
        return self.outcomes is not None

    def step(self, seconds=0.05) -> bool:
        """Go on for about `seconds` (at least one step); True when the shot is solved."""
        t0 = time.perf_counter()
        while not self.finished:
            try:
                self.done, self.total = next(self._steps)
            except StopIteration as stop:
                self.outcomes = list(stop.value)
            if time.perf_counter() - t0 >= seconds:
                break
        return self.finished

    def run(self):
        while not self.step(seconds=1e9):
            pass
        return self.outcomes

    def cancel(self):
        self._steps.close()


def write(context, shot_plan: ShotPlan, outcomes) -> str:
    """Pose and key every frame with a pose; returns the report's line."""
    scene = context.scene
    plan = shot_plan.plan
    ob = plan.armature
    if ob.name not in scene.objects:
        raise BadInput(WHERE, f"the armature {ob.name!r} is gone")
    solved, failed = [], []
    for frame, fig, outcome in zip(shot_plan.frames, shot_plan.figures, outcomes):
        if isinstance(fig, str) or fig.skip or not isinstance(outcome, Result):
            # no markers to place the rig by (or no pose): the Action interpolates the frame
            why = fig if isinstance(fig, str) else "skipped" if fig.skip else outcome
            failed.append((frame, why))
        else:
            solved.append((frame, fig, outcome))
    if not solved:
        f, why = failed[0]
        raise BadInput(WHERE, f"no frame has a pose (frame {f}: {why})")
    bones = plan.mapping.bones()
    ad = ob.animation_data
    action = None if ad is None else ad.action
    if action is not None:         # the frames are posed as core says, not as the Action holds
        slot = ad.action_slot
        ad.action = None
    current = scene.frame_current
    rows = []
    try:
        for frame, fig, result in solved:
            scene.frame_set(frame)          # the camera as it is on that frame (a panning camera)
            frame_plan = replace(plan, figure=fig, plane=image_plane(scene))
            write_pose(context, frame_plan, result)
            rows.append(keying.pose_channels(ob, bones) + keying.object_channels(ob))
    finally:
        if action is not None:
            ob.animation_data.action = action
            ob.animation_data.action_slot = slot
    keying.ensure_action(ob, f"{ob.name} Posture")
    keying.set_channel_keys(ob, [f for f, _, _ in solved], rows)
    scene.frame_set(current)
    note = ""
    if failed:
        listed = "; ".join(f"frame {f}: {why}" for f, why in failed[:3])
        note = f"; {len(failed)} without a pose, interpolated ({listed}{'; ...' if len(failed) > 3 else ''})"
    info = (f"{len(solved)} frames keyed on {ob.name} ({solved[0][0]} to {solved[-1][0]}, "
            f"action {ob.animation_data.action.name!r}){note}")
    scene.posture.shot_info = info
    return info
