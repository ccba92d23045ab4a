"""Settings, on the data they belong to (Rigify's habit).

Scene.posture          the reference photo (or sequence, or movie), its camera, the root direction, the
                       library source, the shot's skipped frames, the person box of the detector,
                       and (.result) the scene's last
                       reconstruction: saved and undone with it
Object.posture         per object: what a Posture helper object is (marker, image, IK helper), a
                       marker's detector confidence
                       and, on armatures, the bone mapping, how the torso is shared and whether
                       the rig has the person's proportions
WindowManager.posture  session state, of no file: the library in memory (it survives File > Open
                       with Load UI off, as that library does)
"""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       FloatVectorProperty, IntProperty, PointerProperty, StringProperty)

from ..core.body import ROOT_DIRECTION_NAMES

# What the camera sees, in words an artist reads at a glance (CONTRACT §2).
ROOT_DIRECTION_HELP = {
    "front": "The person faces the camera",
    "front-left": "Three-quarter view, the person's left side nearer the camera",
    "left": "Left profile: the person faces image-left",
    "back-left": "Three-quarter back view, the person's left side nearer",
    "back": "The camera sees the person's back",
    "back-right": "Three-quarter back view, the person's right side nearer",
    "right": "Right profile: the person faces image-right",
    "front-right": "Three-quarter view, the person's right side nearer the camera",
}
ROOT_DIRECTION_ITEMS = [("AUTO", "Auto", "Let the retrieval try all eight directions", 0)] + [
    (str(k), name.replace("-", " ").title(), ROOT_DIRECTION_HELP[name], k)
    for k, name in enumerate(ROOT_DIRECTION_NAMES, start=1)]

RIG_PRESET_ITEMS = [
    ("AUTO", "Auto", "Recognise the rig by its bone names"),
    ("MANNEQUIN", "Mannequin", "The armature made by Create Mannequin"),
    ("RIGIFY_META", "Rigify Metarig", "A Rigify metarig (spine, upper_arm.L, ...)"),
    ("RIGIFY_RIG", "Rigify Rig (FK)", "A generated Rigify rig: the FK controls are posed"),
    ("MIXAMO", "Mixamo", "A Mixamo rig (mixamorig:Hips, LeftArm, ...)"),
    ("CUSTOM", "Custom", "The mapping table below, filled in by hand"),
]


def _reference_start_changed(self, context):
    """The reference (its image empty, its tracking clip) starts at the new frame."""
    from .scene import follow_scene_frame
    if self.image_object is not None and self.image_object.data is not None:
        follow_scene_frame(self.image_object, self.id_data)
    if self.clip is not None:
        self.clip.frame_start = self.reference_start


def _is_camera(self, ob):
    return ob.type == 'CAMERA'


def _is_armature(self, ob):
    return ob.type == 'ARMATURE'


class POSTURE_PG_path(bpy.types.PropertyGroup):
    path: StringProperty(name="Path", subtype='FILE_PATH')


class POSTURE_PG_segment_bones(bpy.types.PropertyGroup):
    """One row of the bone mapping: a segment of CONTRACT §1 and its bone chain."""
    # `name` (inherited) holds the segment name
    bones: StringProperty(
        name="Bones",
        description="Bone(s) of this segment, parent first, separated by commas "
                    "(several bones share the segment, e.g. a spine of three bones for the torso)")


class POSTURE_PG_frame(bpy.types.PropertyGroup):
    frame: IntProperty(name="Frame")


class POSTURE_PG_candidate(bpy.types.PropertyGroup):
    posture: IntProperty(name="Posture")
    score: FloatProperty(name="Score")
    source: StringProperty(name="Source")
    frame: IntProperty(name="Frame")


class POSTURE_PG_depth_sign(bpy.types.PropertyGroup):
    # `name` holds the segment name
    sign: IntProperty(name="Sign", description="+1: the child joint is nearer the camera; -1: farther; 0: flat")


class POSTURE_PG_reference(bpy.types.PropertyGroup):
    posture: IntProperty(name="Posture")


class POSTURE_PG_residual(bpy.types.PropertyGroup):
    # `name` holds the joint name
    px: FloatProperty(name="Distance (px)", description="How far the posed joint lies from its marker")


class POSTURE_PG_result(bpy.types.PropertyGroup):
    """The scene's last reconstruction: the armature it posed, what core needs to solve it again
    (core.reconstruct.Solve: the fits, weights and scale follow from these and the markers), and
    what the panel lists."""
    armature: PointerProperty(name="Posed Armature", type=bpy.types.Object, poll=_is_armature)
    rig_is_person: BoolProperty(name="Rig Is the Person", description="The solve had the rig's lengths as the "
                                "person's (a flip or a choice solves it again with the same figure)")
    root_direction: IntProperty(name="Root Direction", default=0, description="0: no reconstruction yet")
    proportions: IntProperty(name="Proportions", description="Library posture whose proportions fill unmeasured segments")
    references: CollectionProperty(type=POSTURE_PG_reference)
    pivotal: IntProperty(name="Pivotal Posture")
    pitch_deg: FloatProperty(name="Camera Pitch", description="The reference camera's pitch the solve estimated "
                             "(degrees, positive = looking down): a flip or a choice keeps it")
    forced: CollectionProperty(type=POSTURE_PG_depth_sign)      # the flips: forced depth signs
    library_size: IntProperty(name="Library Size", description="The library the postures are numbers of")
    library_label: StringProperty(name="Library")
    candidates: CollectionProperty(type=POSTURE_PG_candidate)  # the list the artist chooses from
    candidate_index: IntProperty(name="Candidate", default=0)
    depth_signs: CollectionProperty(type=POSTURE_PG_depth_sign)  # of the pose shown
    info: StringProperty(name="Result")
    core_ms: FloatProperty(name="Core Time (ms)", description="Retrieval and reconstruction, last solve")
    # the posed rig against the markers (its proportions may not be the person's)
    residuals: CollectionProperty(type=POSTURE_PG_residual)    # the visible joints
    residual_mean_px: FloatProperty(name="Mean Distance (px)")
    residual_worst_px: FloatProperty(name="Worst Distance (px)")
    residual_worst_joint: StringProperty(name="Worst Joint")


class POSTURE_PG_object(bpy.types.PropertyGroup):
    role: EnumProperty(name="Role", items=[
        ('NONE', "None", ""),
        ('MARKER', "Marker", "A joint marker on the image plane"),
        ('IMAGE', "Image", "The reference image in front of the reference camera"),
        ('IK_TARGET', "IK Target", "Feet on the floor: ankle target"),
        ('IK_POLE', "IK Pole", "Feet on the floor: knee pole target"),
    ], default='NONE')
    joint: StringProperty(name="Joint", description="The joint this marker stands for")
    hidden: BoolProperty(name="Hidden", description="The joint is not visible in the photo (keyed per frame "
                                                    "in a shot)")
    # a detector's marker (detection.py; keyed per frame in a shot): its confidence holds while
    # the marker stays where the detector put it (scene.marker_confidence)
    confidence: FloatProperty(name="Confidence", default=1.0, min=0.0, max=1.0,
                              description="How sure the 2D pose detector was of this joint (1: placed by hand)")
    detected_at: FloatVectorProperty(name="Detected At", size=3, subtype='TRANSLATION',
                                     description="The location the detector gave the marker")
    noise: FloatProperty(name="Marker Noise", default=0.0, min=0.0,
                         description="How far off the detector's markers may be, in pixels (the figure's "
                                     "marker_noise_px; 0: placed by hand)")
    # ... and the detector's own 3D guess of the joint (its figure's detector_joints3d: CONTRACT §2's
    # camera frame), which weighs on the depths while the marker stays where the detector put it
    has_guess_3d: BoolProperty(name="Has 3D Guess", description="The detector also guessed this joint in 3D")
    guess_3d: FloatVectorProperty(name="3D Guess", size=3,
                                  description="The detector's 3D guess of the joint (x right, y up, z toward the camera)")
    # armatures
    rig_preset: EnumProperty(name="Rig", items=RIG_PRESET_ITEMS, default='AUTO',
                             description="How bones are found for the nine segments")
    bone_map: CollectionProperty(type=POSTURE_PG_segment_bones)
    torso_share: EnumProperty(
        name="Torso Share",
        items=[('RIGID', "Rigid", "The torso is one rigid segment (the paper's model): the first bone of the "
                                  "chain takes the whole rotation, the others keep their rest pose"),
               ('EVEN', "Even", "The rotation is spread evenly over the chain's bones, then the first bone "
                                "corrects the chain so it ends on the reconstructed torso direction")],
        default='RIGID')
    rig_is_person: BoolProperty(
        name="Rig Is the Person",
        description="This rig has the person's proportions (a scanned actor's rig): its bone lengths are "
                    "given to the reconstruction as the person's. Off: the person's proportions are "
                    "estimated from the markers and the rig only takes the directions",
        default=False)


class POSTURE_PG_scene(bpy.types.PropertyGroup):
    image: PointerProperty(name="Image", type=bpy.types.Image)
    camera: PointerProperty(name="Reference Camera", type=bpy.types.Object, poll=_is_camera)
    image_object: PointerProperty(name="Image Empty", type=bpy.types.Object)
    reference_start: IntProperty(name="Reference Start", default=1, update=_reference_start_changed,
                                 description="Scene frame showing the first image of the reference sequence or "
                                             "movie (a figure's frame 0)")
    reference_frames: IntProperty(name="Reference Frames", default=1, min=1,
                                  description="How many frames the reference has (1: a still photo)")
    skipped_frames: CollectionProperty(type=POSTURE_PG_frame)  # frames of the shot without usable markers
    clip: PointerProperty(name="Tracking Clip", type=bpy.types.MovieClip,
                          description="The reference as a movie clip, for Blender's tracker")
    shot_info: StringProperty(name="Shot", description="The last Reconstruct Sequence")
    # the person to detect (Detect Markers): two corners in the image's pixels (top-left origin)
    use_box: BoolProperty(name="Person Box", default=False,
                          description="Detect Markers looks for the person inside this box (in a shot: on its "
                                      "first frame, then the person of the frame before)")
    box_min: FloatVectorProperty(name="Box From (px)", size=2, default=(0.0, 0.0),
                                 description="The box's top-left corner, pixels from the image's top-left")
    box_max: FloatVectorProperty(name="Box To (px)", size=2, default=(0.0, 0.0),
                                 description="The box's bottom-right corner, pixels from the image's top-left")
    image_width: IntProperty(name="Width", description="Reference image width in pixels", default=0, min=0)
    image_height: IntProperty(name="Height", description="Reference image height in pixels", default=0, min=0)
    projection: EnumProperty(
        name="Projection",
        items=[('ORTHO', "Orthographic", "Scaled orthographic camera, the paper's model (no focal length needed)"),
               ('PERSP', "Perspective", "Perspective camera with a known focal length")],
        default='ORTHO')
    focal_px: FloatProperty(name="Focal Length (px)", default=1000.0, min=1.0,
                            description="The photo's focal length in pixels (perspective only)")
    use_principal_point: BoolProperty(name="Principal Point", default=False,
                                      description="The photo's principal point is known (else the image centre)")
    principal_point: FloatVectorProperty(name="Principal Point (px)", size=2, default=(0.0, 0.0))
    image_distance: FloatProperty(name="Image Distance", default=20.0, min=0.01, unit='LENGTH',
                                  description="Distance from the camera to the image plane")
    plane_size: FloatProperty(name="Image Size", default=2.5, min=0.001, unit='LENGTH',
                              description="Size of the image's longer side on the image plane (orthographic)")
    root_direction: EnumProperty(name="Root Direction", items=ROOT_DIRECTION_ITEMS, default='1',
                                 description="Where the camera stands around the person (CONTRACT §2)")
    pitch_source: EnumProperty(
        name="Camera Pitch",
        items=[('ESTIMATE', "Estimate", "Estimate the photo camera's pitch from the markers (Stand Upright then "
                                        "tilts the reference camera to it, so the rig stands on the world's floor)"),
               ('CAMERA', "Reference Camera", "The reference camera's own tilt is the photo camera's pitch "
                                              "(level: 0; Stand Upright sets it to the estimate)")],
        default='ESTIMATE')
    feet_on_floor: BoolProperty(name="Feet on Floor (core)", default=False,
                                description="Apply the paper's feet-floor constraint inside the reconstruction")
    top_k: IntProperty(name="Candidates", default=10, min=1, max=100,
                       description="How many alternatives the retrieval lists")
    armature: PointerProperty(name="Armature", type=bpy.types.Object, poll=_is_armature,
                              description="The armature to pose (else the active armature)")
    library_source: EnumProperty(
        name="Library",
        items=[('BUILTIN', "Built-in", "The built-in default posture library"),
               ('FILES', "BVH Files", "BVH files and folders (and posture-positions/1 .npz files)"),
               ('LIBRARY', "Library File", "A library saved by `python -m core build-library`"),
               ('ACTIONS', "Actions", "The armature Actions of this .blend file")],
        default='BUILTIN')
    library_files: CollectionProperty(type=POSTURE_PG_path)
    library_file: StringProperty(name="Library File", subtype='FILE_PATH')
    library_step: IntProperty(name="Step", default=1, min=1, description="Use every N-th frame")
    library_unit: StringProperty(name="Unit", default="",
                                 description="BVH unit (m, cm, mm, in, or metres per unit); empty: guess")
    result: PointerProperty(type=POSTURE_PG_result)


class POSTURE_PG_window(bpy.types.PropertyGroup):
    library_count: IntProperty(name="Postures", default=-1)
    library_label: StringProperty(name="Library")


classes = (POSTURE_PG_path, POSTURE_PG_segment_bones, POSTURE_PG_frame, POSTURE_PG_candidate, POSTURE_PG_depth_sign,
           POSTURE_PG_reference, POSTURE_PG_residual, POSTURE_PG_result, POSTURE_PG_object, POSTURE_PG_scene,
           POSTURE_PG_window)


def register_properties():
    bpy.types.Scene.posture = PointerProperty(type=POSTURE_PG_scene)
    bpy.types.Object.posture = PointerProperty(type=POSTURE_PG_object)
    bpy.types.WindowManager.posture = PointerProperty(type=POSTURE_PG_window)


def unregister_properties():
    del bpy.types.WindowManager.posture
    del bpy.types.Object.posture
    del bpy.types.Scene.posture

