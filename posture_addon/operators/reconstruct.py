"""Steps 6-7: reconstruct, alternatives, depth flips (what each keeps: core.reconstruct.resolve)."""

import bpy
from bpy.props import IntProperty, StringProperty

from ...core.errors import BadInput
from .. import reconstruction as rc
from ..rigs import posing_note
from ._base import guarded


def _words(segment):
    return segment.replace("_", " ")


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
            last = context.scene.posture.result
            return f"Posed with {last.info}; {rc.residual_note(last)}{note}"
        return guarded(self, run)


class POSTURE_OT_choose_candidate(bpy.types.Operator):
    """Solve the last reconstruction again with another of its candidates as the pivotal posture
    (the same references and flips; the chosen one weighs most)"""
    bl_idname = "posture.choose_candidate"
    bl_label = "Use Candidate"
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Index", default=0, min=0, description="Row of the candidates list")

    def execute(self, context):
        def run():
            rows = context.scene.posture.result.candidates
            rc.stored_solve(context, "Alternatives")
            if not 0 <= self.index < len(rows):
                raise BadInput("Alternatives", f"there is no candidate {self.index}")
            posture = rows[self.index].posture
            rc.run_again(context, "Alternatives", candidate=posture)
            return f"Candidate {posture}"
        return guarded(self, run)


class POSTURE_OT_flip_depth(bpy.types.Operator):
    """Flip a segment toward / away from the camera within the same solve (what the joint limits then
    change below it is named in the report)"""
    bl_idname = "posture.flip_depth"
    bl_label = "Flip Depth"
    bl_options = {'REGISTER', 'UNDO'}

    segment: StringProperty(name="Segment", description="One of the nine segments, e.g. left_lower_arm")

    def execute(self, context):
        def run():
            result = rc.run_again(context, "Depth flip", flip=self.segment)
            word = "toward" if result.depth_signs[self.segment] > 0 else "away from"
            message = f"{_words(self.segment)} now points {word} the camera"
            if result.changed:
                message += "; also changed: " + ", ".join(map(_words, result.changed))
            return message
        return guarded(self, run)


class POSTURE_OT_stand_upright(bpy.types.Operator):
    """Tilt the reference camera to the photo camera's estimated pitch, so that the rig stands upright
    on the world's floor as the person did (the photo and the markers go with the camera)"""
    bl_idname = "posture.stand_upright"
    bl_label = "Stand Upright"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            result = rc.stand_upright(context, "Stand Upright")
            return (f"The reference camera now looks {'down' if result.pitch_deg >= 0 else 'up'} by "
                    f"{abs(result.pitch_deg):.1f} degrees; the rig stands on the world's floor")
        return guarded(self, run)


classes = (POSTURE_OT_reconstruct, POSTURE_OT_choose_candidate, POSTURE_OT_flip_depth, POSTURE_OT_stand_upright)
