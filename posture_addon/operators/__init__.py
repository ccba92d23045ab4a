"""The operators, one module per step of the artist's path (issue 4)."""

from . import detect, feet, figure_io, image, keying, library, markers, reconstruct, rig

classes = (*image.classes, *markers.classes, *figure_io.classes, *library.classes, *rig.classes,
           *reconstruct.classes, *feet.classes, *keying.classes, *detect.classes)
