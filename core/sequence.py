"""A shot: the figures of one person seen by one camera, frame after frame (CONTRACT §6,
reconstruct-sequence).

The interface (callers: core.cli, core.evaluate's sequence protocol, the Blender add-on):

    solve_shot(figures, library, ...)     a generator: yields (done, total) as it goes, so that a
                                          caller can show progress or stop (a Blender modal
                                          operator steps it); returns the frames' outcomes
    reconstruct_sequence(figures, ...)    runs solve_shot to the end

An outcome per figure, in the figures' order: a core.reconstruct.Result, or a str (why that frame
has none: a skipped frame, bad markers). A figure given as a str is a frame whose file could not be
read (its message is passed through).
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import BadInput
from .figure import Figure
from .reconstruct import Options, reconstruct


@dataclass(frozen=True)
class SequenceOptions:
    """How a shot is solved."""
    per_frame: bool = False         # True: every frame on its own, as `reconstruct` does


def solve_shot(figures, library, *, top_k: int = 10, feet_on_floor: bool | None = None,
               options: Options = Options(), sequence: SequenceOptions = SequenceOptions()):
    outcomes = []
    for i, fig in enumerate(figures):
        if isinstance(fig, str):
            outcomes.append(fig)
        elif fig.skip:
            outcomes.append("skipped: the frame has no markers")
        else:
            try:
                outcomes.append(reconstruct(fig, library, top_k=top_k, feet_on_floor=feet_on_floor,
                                            options=options))
            except BadInput as exc:
                outcomes.append(exc.problem)
        yield i + 1, len(figures)
    return outcomes


def reconstruct_sequence(figures: list[Figure | str], library, *, progress=None, **kwargs) -> list:
    """Every frame's outcome (see the module's docstring); progress(done, total) as it goes."""
    steps = solve_shot(figures, library, **kwargs)
    while True:
        try:
            done, total = next(steps)
        except StopIteration as stop:
            return stop.value
        if progress is not None:
            progress(done, total)
