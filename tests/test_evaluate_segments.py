"""The per-figure hook of the evaluation and benchmarks/segments.py's measures."""

from types import SimpleNamespace

import numpy as np

from benchmarks.segments import figure_measures, tables
from core.body import JOINT_INDEX as J, SEGMENT_INDEX
from core.evaluate import evaluate
from core.library import PostureLibrary
from tests.postures import random_postures

LIBRARY = PostureLibrary.from_joints(random_postures(200, seed=11))
CLIP = SimpleNamespace(source="runner_02.bvh", frames=np.arange(30), joints=random_postures(30, seed=12), height=1.7)


def test_observe_sees_every_figure_with_its_record():
    seen = []
    records = evaluate(LIBRARY, [CLIP], seed=0, every=10, observe=lambda *a: seen.append(a))
    assert [r for r, _, _ in seen] == records and len(records) == 3
    for record, estimate, truth in seen:
        assert estimate.shape == truth.shape == (14, 3)
        assert np.isclose(figure_measures(estimate, truth, CLIP.height)["joint_mm"].mean(), record.pa_mpjpe)


def test_the_truth_measures_no_error_and_a_longer_forearm_its_ratio():
    truth = random_postures(1, seed=13)[0]
    exact = figure_measures(truth, truth, 1.7)
    assert np.allclose(exact["angle"], 0, atol=1e-5) and np.allclose(exact["ratio"], 0)
    assert np.allclose(exact["joint_mm"], 0, atol=1e-9) and abs(exact["turn"]) < 1e-5
    assert np.array_equal(exact["correct"], exact["counted"])
    longer = truth.copy()
    longer[J["left_wrist"]] += 0.5 * (truth[J["left_wrist"]] - truth[J["left_elbow"]])
    ratio = figure_measures(longer, truth, 1.7)["ratio"]
    assert ratio[SEGMENT_INDEX["left_lower_arm"]] > 0 > ratio[SEGMENT_INDEX["torso"]]


def test_the_tables_name_every_clip_segment_and_joint():
    rows = []
    evaluate(LIBRARY, [CLIP], seed=1, every=10,
             observe=lambda rec, est, truth: rows.append((rec, figure_measures(est, truth, CLIP.height))))
    text = tables({"runner_02": rows})
    assert "| runner_02 |" in text and "| all " in text and "| right_lower_leg " in text and "| right_ankle " in text
