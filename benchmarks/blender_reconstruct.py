"""The Reconstruct click in Blender, headless: gather, retrieve, reconstruct, pose, place, update.

    .venv/bin/python benchmarks/blender_reconstruct.py [--postures 20000] [--repeats 20] [--builtin]

Issue 4 asks for under 100 ms with a 20,000-posture library loaded. Prints the
click's min / median / max in ms and core's share, against the bare core call
on the same figure in the same run (the ratio is the Blender layer's cost).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def load_extension():
    spec = importlib.util.spec_from_file_location("posture_bench", ROOT / "__init__.py",
                                                  submodule_search_locations=[str(ROOT)])
    module = importlib.util.module_from_spec(spec)
    sys.modules["posture_bench"] = module
    spec.loader.exec_module(module)
    return module


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--postures", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--builtin", action="store_true", help="the built-in library instead of random postures")
    args = parser.parse_args(argv)
    import bpy

    extension = load_extension()
    extension.register()
    try:
        from posture_bench.posture_addon.benchmark import bench_reconstruct
        library = None
        if args.builtin:
            from posture_bench.core.builtin import load_builtin_library
            library = load_builtin_library()
        result = bench_reconstruct(library=library, n_postures=args.postures, repeats=args.repeats)
        print(f"bpy {bpy.app.version_string}: " + json.dumps(result, default=float))
    finally:
        extension.unregister()


if __name__ == "__main__":
    main()
