"""The operators, one module per step of the artist's path (issue 4; a shot's: issue 10; the detector: issue 11)."""

from . import (bvh_export, detect, feet, figure_io, image, keying, library, markers, person_box, reconstruct, rig,
               shot, shot_reconstruct)

classes = (*image.classes, *markers.classes, *detect.classes, *person_box.classes, *figure_io.classes,
           *shot.classes, *library.classes, *rig.classes, *reconstruct.classes, *shot_reconstruct.classes,
           *feet.classes, *keying.classes, *bvh_export.classes)
