"""Sample scenes of Posture: the add-on's mannequin posed, rendered and marked (see build.py)."""
