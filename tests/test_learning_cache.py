"""The per-dataset learning cache (gpstudy.learning_cache) and the isolated searches it relies on.

Oracles: a learn without a cache on the same data (records must be equal, bit
for bit), and the cache's own counters in ``meta["cache"]``.
"""

import json
import logging

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from gpcore.sphere import chordal_distances
from gpstudy.datasets import Datasets
from gpstudy.evaluator import SharedEvaluator
from gpstudy.learning import CRITERIA, learn
from gpstudy.learning_cache import LearningCache, dataset_keys
from gpstudy.search import Lattice, lattice_search
from test_learning import _datasets

SETTINGS = dict(bounds=(0.1, 3.0), noise_ratio_bounds=(1e-3, 2.0), grid=4, levels=2)


@pytest.fixture(autouse=True)
def _one_blas_thread():
    with threadpool_limits(1):
        yield


@pytest.fixture(scope="module")
def data():
    return _datasets()[0]


def _learn(data, cache=None, kernel="kp0", **kw):
    return learn(SharedEvaluator(kernel, data), cache=cache, **{**SETTINGS, **kw})


def _changed(data, scene, factor=1.5):
    """``data`` with the samples and reference of ``scene`` scaled (a changed scene, same labels)."""
    cols = np.array([s == scene for s, _ in data.labels])
    T, ref = data.targets.copy(), data.reference.copy()
    T[:, cols] *= factor
    ref[:, cols] *= factor
    clamp = np.where(cols, data.clamp * factor, data.clamp)
    return Datasets(data.X, T, data.rotations, data.labels, data.eval_dirs, ref, data.weights, clamp, data.log_floor)


def _untimed(records):
    """The records without their wall seconds (the only field two runs of the same search may differ in)."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in records]


def _counts(res):
    return {k: res.meta["cache"][k] for k in ("enabled", "reused", "searched")}


def _of(records, scene):
    return [r for r in records if r["scene"] == scene]


@pytest.fixture(scope="module")
def filled(data, tmp_path_factory):
    """A cache filled by one learn, and that learn's result."""
    cache = LearningCache(tmp_path_factory.mktemp("cache"))
    return cache, _learn(data, cache)


def test_a_second_learn_on_the_same_data_searches_nothing_and_returns_the_same_records(data, filled):
    cache, first = filled
    D = data.targets.shape[1]
    assert _counts(first) == {"enabled": True, "reused": 0, "searched": D}
    assert len(list(cache.directory.glob("*.json"))) == D
    again = _learn(data, cache)
    assert _counts(again) == {"enabled": True, "reused": D, "searched": 0}
    assert again.meta["cache"]["searched_datasets"] == []
    assert again.meta["unique_points"] == 0 and again.points == {}
    assert again.records == first.records
    assert json.dumps(again.records, sort_keys=True) == json.dumps(first.records, sort_keys=True)


def test_a_changed_scene_is_searched_again_and_the_others_are_reused_bit_for_bit(data, filled):
    cache, first = filled
    rerun = _learn(_changed(data, "tilt"), cache)
    per_scene = sum(s == "tilt" for s, _ in data.labels)
    assert _counts(rerun) == {"enabled": True, "reused": data.targets.shape[1] - per_scene, "searched": per_scene}
    assert rerun.meta["cache"]["searched_datasets"] == [["tilt", r] for s, r in data.labels if s == "tilt"]
    assert _of(rerun.records, "lobe") == _of(first.records, "lobe")
    assert _of(rerun.records, "tilt") != _of(first.records, "tilt")
    assert [(r["criterion"], r["scene"], r["r"]) for r in rerun.records] == \
        [(r["criterion"], r["scene"], r["r"]) for r in first.records]


@pytest.mark.parametrize("kernel", ["kp0", "ks"])
def test_a_scene_added_on_a_cache_of_the_others_costs_what_it_costs_alone(data, tmp_path, kernel):
    """The increment is the new scene's own learning: its records are bit for bit those of a learn of
    that scene alone, from the same points and factorisations (what issue 12's 1/4 bar compares)."""
    added = [d for d, (s, _) in enumerate(data.labels) if s == "tilt"]
    cache = LearningCache(tmp_path)
    _learn(data.subset([d for d in range(len(data.labels)) if d not in added]), cache, kernel)
    inc, alone = _learn(data, cache, kernel), _learn(data.subset(added), None, kernel)
    assert inc.meta["cache"]["searched"] == len(added)
    assert _untimed(_of(inc.records, "tilt")) == _untimed(alone.records)
    for k in ("unique_points", "factorizations", "rmse_passes", "band_forms", "shift_factors", "rounds"):
        assert inc.meta[k] == alone.meta[k], k


def test_the_evaluator_that_hands_its_search_to_a_subset_builds_no_distance_matrix(data, filled):
    """Its distance matrices are built at first use: a rerun holds only the subset's (half the memory at N = 4000)."""
    cache, _ = filled
    ev = SharedEvaluator("kp0", _changed(data, "tilt"))
    learn(ev, cache=cache, **SETTINGS)
    assert ev._distances is None and ev._cross is None and ev.factorizations == ev.rmse_passes == 0
    # at first use they are what an eager build gives, so no value depends on when they were built
    np.testing.assert_array_equal(SharedEvaluator("kp0", data).distances, chordal_distances(data.X))


def test_an_isolated_scene_searched_again_reaches_exactly_what_a_fresh_learn_reaches(data, tmp_path):
    """isolate="scene": a scene's searches see only their own points, so searching it alone on a
    cache of the others gives what a learn of every scene gives (up to the last bits of the
    solves, which depend on how many columns share them)."""
    cache = LearningCache(tmp_path)
    _learn(data, cache, isolate="scene")
    new = _changed(data, "tilt")
    rerun, fresh = _learn(new, cache, isolate="scene"), _learn(new, isolate="scene")
    assert rerun.meta["cache"]["searched"] == sum(s == "tilt" for s, _ in data.labels)
    for a, b in zip(_of(rerun.records, "tilt"), _of(fresh.records, "tilt")):
        assert (a["converged"], a["polls"], a["rounds"]) == (b["converged"], b["polls"], b["rounds"])
        for k in ("value", "noise_ratio", "objective", "log_likelihood", "rmse", "rmse_clamped"):
            assert a[k] == pytest.approx(b[k], rel=1e-12, abs=1e-9), k


def test_a_malformed_entry_is_ignored_logged_and_recomputed(data, tmp_path, caplog):
    cache = LearningCache(tmp_path)
    first = _learn(data, cache)
    files = sorted(tmp_path.glob("*.json"))
    files[0].write_text(files[0].read_text()[:40])  # a truncated entry
    entry = json.loads(files[1].read_text())
    entry["records"][0]["value"] = "not a number"
    files[1].write_text(json.dumps(entry))
    with caplog.at_level(logging.WARNING):
        again = _learn(data, cache)
    assert sum("ignoring" in m for m in caplog.messages) == 2
    searched = again.meta["cache"]["searched_datasets"]
    assert 1 <= len(searched) <= 2
    assert all(a == b for a, b in zip(again.records, first.records) if [a["scene"], a["r"]] not in searched)
    assert [(r["criterion"], r["scene"], r["r"]) for r in again.records] == \
        [(r["criterion"], r["scene"], r["r"]) for r in first.records]
    # the entries are whole again: a third learn searches nothing
    assert _learn(data, cache).meta["cache"]["searched"] == 0


@pytest.mark.parametrize("change", [dict(grid=5), dict(levels=3), dict(noise_ratio_bounds=(1e-2, 2.0)),
                                    dict(ftol=1e-5), dict(criteria=("mle",)), dict(kernel="ks"),
                                    dict(mean="sample"), dict(isolate="dataset"), dict(exhaustive=("rmse",))])
def test_changing_a_setting_invalidates_every_entry(data, filled, change):
    cache, _ = filled
    kw = dict(change)
    kernel = kw.pop("kernel", "kp0")
    mean = kw.pop("mean", "gls")
    res = learn(SharedEvaluator(kernel, data, mean=mean), cache=cache, **{**SETTINGS, **kw})
    assert res.meta["cache"]["reused"] == 0


def test_keys_change_with_one_bit_of_a_dataset_and_with_the_context(data):
    ev = SharedEvaluator("kp0", data)
    keys = dataset_keys(ev, {"grid": 4})
    assert len(set(keys)) == len(keys) == data.targets.shape[1]
    assert keys == dataset_keys(SharedEvaluator("kp0", data), {"grid": 4})
    T = data.targets.copy()
    T[7, 1] = np.nextafter(T[7, 1], np.inf)
    bumped = Datasets(data.X, T, data.rotations, data.labels, data.eval_dirs, data.reference, data.weights,
                      data.clamp, data.log_floor)
    other = dataset_keys(SharedEvaluator("kp0", bumped), {"grid": 4})
    assert [a == b for a, b in zip(keys, other)] == [d != 1 for d in range(len(keys))]
    assert dataset_keys(ev, {"grid": 4}, {"metrics": {"clamp_quantile": 0.99}}) != keys
    ref = data.reference.copy()
    ref[0, 2] += 1e-9
    shifted = Datasets(data.X, data.targets, data.rotations, data.labels, data.eval_dirs, ref, data.weights,
                       data.clamp, data.log_floor)
    assert dataset_keys(SharedEvaluator("kp0", shifted), {"grid": 4})[2] != keys[2]


def test_without_a_cache_nothing_is_reused(data):
    res = _learn(data)
    assert _counts(res) == {"enabled": False, "reused": 0, "searched": data.targets.shape[1]}


def test_a_circle_of_searches_ends_where_it_ends_alone():
    """lattice_search with circles: column 0's searches see only their own points, so running
    column 1 beside them (whose minimum the jump would otherwise move them to) changes nothing."""
    lattice = Lattice((0.0, 0.0), (1.0, 1.0), (3, 3), 3)
    centres = np.array([[0.2, 0.7], [0.9, 0.1]])

    def evaluate(requests):
        out = {}
        for p, groups in requests.items():
            x = lattice.coords(p)
            d = np.sum((x - centres) ** 2, axis=1)
            f = np.array([d[0] + 0.1 - 2 * np.exp(-d[1] / 0.005), d[1]])  # a narrow deep well of column 0 at 1's minimum
            out.update({(p, g): f for g in groups})
        return out

    alone = lattice_search(evaluate, lattice, ["a"], [0], circles={0: 0})
    both = lattice_search(evaluate, lattice, ["a", "a"], [0, 1], circles={0: 0, 1: 1})
    shared = lattice_search(evaluate, lattice, ["a", "a"], [0, 1])
    assert both.results[0].index == alone.results[0].index
    assert both.results[0].value == alone.results[0].value
    assert shared.results[0].value < alone.results[0].value  # the jump of the shared search took the other well
