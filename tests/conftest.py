import os

from hypothesis import settings

# Two cores, bpy perhaps loaded: no deadlines, reproducible examples (GUIDE.md).
settings.register_profile("posture", deadline=None, derandomize=True, max_examples=60)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "posture"))
