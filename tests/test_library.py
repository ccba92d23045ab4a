"""The posture library (Sec. 2.1): build, save and load, add and remove; its bad files."""

import numpy as np
import pytest

from core.body import facing
from core.errors import BadInput
from core.library import LIBRARY_FORMAT, PostureLibrary, build_library, load_library, load_positions
from core.tables import bin_codes
from core.body import segment_vectors
from tests.bvh_text import CMU_HUMANOID, channel_count, make_bvh_text
from tests.postures import random_postures


def test_postures_are_facing_normalised_and_tables_follow():
    joints = random_postures(30, seed=1) @ np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0.0]]).T + 5.0
    lib = PostureLibrary.from_joints(joints, "clip.bvh", np.arange(30) * 2)
    assert len(lib) == 30 and lib.source(3) == "clip.bvh" and lib.frame[3] == 6
    assert np.allclose(facing(lib.joints.astype(float)), [0, 0, 1], atol=1e-5)
    assert np.allclose(lib.joints[:, 0], 0)
    assert np.allclose(np.linalg.norm(lib.unit_vectors, axis=-1), 1, atol=1e-6)


def test_save_load_round_trip_and_add_remove(tmp_path):
    a = PostureLibrary.from_joints(random_postures(20, seed=2), "a.bvh")
    b = PostureLibrary.from_joints(random_postures(10, seed=3), "b.bvh")
    a.add(b)
    assert len(a) == 30 and a.source(25) == "b.bvh"
    assert np.array_equal(a.codes, bin_codes(segment_vectors(a.joints), a.bins))
    a.remove([0, 21])
    assert len(a) == 28 and a.source(19) == "b.bvh"
    assert np.array_equal(a.codes, bin_codes(segment_vectors(a.joints), a.bins))
    path = tmp_path / "lib.npz"
    a.save(path)
    back = load_library(path)
    assert np.array_equal(back.joints, a.joints) and np.array_equal(back.codes, a.codes)
    assert [back.source(i) for i in range(28)] == [a.source(i) for i in range(28)]
    assert list(tmp_path.iterdir()) == [path]   # no temporary left behind


def test_build_from_bvh_and_positions(tmp_path):
    rng = np.random.default_rng(0)
    frames = 12
    motion = rng.uniform(-20, 20, (frames, channel_count(CMU_HUMANOID)))
    motion[:, :3] = [0, 95, 0]
    (tmp_path / "walk.bvh").write_text(make_bvh_text(CMU_HUMANOID, motion))
    np.savez(tmp_path / "pos.npz", joints=random_postures(5, seed=4), frame=np.arange(5))
    lib = build_library([tmp_path / "walk.bvh", tmp_path / "pos.npz"], step=3)
    assert len(lib) == 4 + 5
    assert sorted(set(lib.source_names)) == ["pos.npz", "walk.bvh"]
    assert lib.frame[:4].tolist() == [0, 3, 6, 9]


def _bad(path, **arrays):
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize("case", ["empty", "garbage", "truncated", "pickled", "version", "missing", "no postures",
                                  "nan"])
def test_bad_library_files(tmp_path, case):
    good = PostureLibrary.from_joints(random_postures(4, seed=5))
    path = tmp_path / "lib.npz"
    good.save(path)
    raw = path.read_bytes()
    fields = dict(np.load(path, allow_pickle=False))
    if case == "empty":
        path.write_bytes(b"")
    elif case == "garbage":
        path.write_bytes(b"this is not a zip file at all")
    elif case == "truncated":
        path.write_bytes(raw[: len(raw) // 2])
    elif case == "pickled":
        fields["source_names"] = np.array([{"evil": 1}], dtype=object)
        np.savez(path, **fields)
    elif case == "version":
        fields["format_version"] = np.int64(LIBRARY_FORMAT + 1)
        np.savez(path, **fields)
    elif case == "missing":
        del fields["codes"]
        np.savez(path, **fields)
    elif case == "no postures":
        PostureLibrary.empty().save(path)
    elif case == "nan":
        fields["joints"][0, 3, 1] = np.nan
        np.savez(path, **fields)
    with pytest.raises(BadInput) as err:
        load_library(path)
    message = str(err.value)
    assert message.startswith(str(path)) and "\n" not in message


def test_bad_positions_file(tmp_path):
    path = _bad(tmp_path / "p.npz", joints=np.zeros((3, 13, 3)))
    with pytest.raises(BadInput, match="N x 14 x 3"):
        load_positions(path)
