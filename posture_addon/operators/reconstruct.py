"""Steps 6-7: reconstruct, alternatives, depth flips."""

import bpy
from bpy.props import IntProperty, StringProperty

from ...core.errors import BadInput
from .. import reconstruction as rc
from ..rigs import posing_note
from ._base import guarded


def rerun_keeping_candidates(context, candidate, depth_signs=None, index=None):
    """Reconstruct again with a chosen pivotal posture, keeping the candidates list the artist chose
    from (a re-run would list the chosen posture's own neighbours instead)."""
    wm = context.window_manager.posture
    keep = [(c.posture, c.score, c.source, c.frame) for c in wm.candidates]
    index = wm.candidate_index if index is None else index
    rc.run(context, candidate=candidate, depth_signs=depth_signs)
    wm.candidates.clear()
    for p, s, src, fr in keep:
        c = wm.candidates.add()
        c.posture, c.score, c.source, c.frame = p, s, src, fr
    wm.candidate_index = index
    return keep


class POSTURE_OT_reconstruct(bpy.types.Operator):
    """Reconstruct the 3D posture of the markers and pose the armature with it"""
    bl_idname = "posture.reconstruct"
    bl_label = "Reconstruct"
    bl_options = {'REGISTER', 'UNDO'}

    candidate: IntProperty(name="Candidate", default=-1, min=-1,
                           description="Library posture to use as the pivotal posture (-1: the best)")

    def execute(self, context):
        def run():
            rc.run(context, candidate=None if self.candidate < 0 else self.candidate)
            note = posing_note(rc.target_armature(context))
            return f"Posed with {context.window_manager.posture.result_info}{note}"
        return guarded(self, run)


class POSTURE_OT_choose_candidate(bpy.types.Operator):
    """Re-apply the pose with another of the retrieval's candidates as the pivotal posture"""
    bl_idname = "posture.choose_candidate"
    bl_label = "Use Candidate"
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Index", default=0, min=0, description="Row of the candidates list")

    def execute(self, context):
        def run():
            cands = context.window_manager.posture.candidates
            if rc.last(context) is None or not cands:
                raise BadInput("Alternatives", "reconstruct first")
            if not 0 <= self.index < len(cands):
                raise BadInput("Alternatives", f"there is no candidate {self.index}")
            posture = cands[self.index].posture
            rc.last(context)["candidates"] = rerun_keeping_candidates(context, posture, index=self.index)
            return f"Candidate {posture}"
        return guarded(self, run)


class POSTURE_OT_flip_depth(bpy.types.Operator):
    """Flip a segment toward / away from the camera and reconstruct again with the same pivotal posture"""
    bl_idname = "posture.flip_depth"
    bl_label = "Flip Depth"
    bl_options = {'REGISTER', 'UNDO'}

    segment: StringProperty(name="Segment", description="One of the nine segments, e.g. left_lower_arm")

    def execute(self, context):
        def run():
            signs, pivotal = rc.flipped_signs(context, self.segment)
            rerun_keeping_candidates(context, pivotal, depth_signs=signs)
            word = "toward" if signs[self.segment] > 0 else "away from"
            return f"{self.segment.replace('_', ' ')} now points {word} the camera"
        return guarded(self, run)


classes = (POSTURE_OT_reconstruct, POSTURE_OT_choose_candidate, POSTURE_OT_flip_depth)
