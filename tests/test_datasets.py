"""The sample-file loader (gpstudy.datasets.load_sample_sets): datasets are named by their files.

Oracle: each dataset's targets and RMSE reference recomputed directly from its
scene's map (EquirectLookup at the rotated Fibonacci set and at the pixel
centres), so a loader that paired a file with the wrong scene fails.
"""

import numpy as np
import pytest

from gpcore import sphere
from gpcore.equirect import EquirectLookup, pixel_directions
from gpcore.metrics import scene_scales
from gpstudy.datasets import SAMPLE_FIELDS, Datasets, eval_grid, load_sample_sets, read_sample_file

N, SEED = 60, 5
RES = {"width": 16, "height": 8}


def _maps():
    """Two scenes that differ everywhere: a bright lobe and a tilt."""
    d = pixel_directions(16, 32)
    lobe = 1.0 + 4.0 * np.exp(8.0 * (d @ np.array([0.6, 0.0, 0.8]) - 1.0))
    return {"lobe": lobe, "tilt": 2.0 + d[..., 0] + 0.5 * d[..., 2]}


def _write(path, label, maps, **override):
    """A sample file as the sample rule writes it (fields of ``override`` replaced or, if None, left out)."""
    scene, r = label
    dirs, rot = sphere.rotated_fibonacci_set(N, SEED, r)
    fields = dict(scene=scene, n=N, r=r, dirs=dirs, values=EquirectLookup(maps[scene])(dirs), rotation=rot, seed=SEED)
    fields.update(override)
    np.savez(path, **{k: v for k, v in fields.items() if v is not None})
    return path


@pytest.fixture
def files(tmp_path):
    """Four datasets (2 scenes x 2 rotations) in files whose names do not tell the scene."""
    maps = _maps()
    labels = [("lobe", 0), ("lobe", 1), ("tilt", 0), ("tilt", 1)]
    return maps, {lab: _write(tmp_path / f"{i}.npz", lab, maps) for i, lab in enumerate(labels)}


def test_datasets_are_labelled_by_their_files_in_any_order(files):
    maps, by_label = files
    P, _ = eval_grid(RES)
    orders = [list(by_label), [("tilt", 1), ("lobe", 0), ("tilt", 0), ("lobe", 1)]]
    results = [load_sample_sets([by_label[lab] for lab in order], maps, RES) for order in orders]
    for data, order in zip(results, orders):
        assert data.labels == order  # read from the files; the datasets come in the order of the paths
        assert np.array_equal(data.X, sphere.fibonacci_sphere(N))
        for d, (scene, r) in enumerate(data.labels):
            dirs, rot = sphere.rotated_fibonacci_set(N, SEED, r)
            assert np.array_equal(data.rotations[d], rot)
            assert np.array_equal(data.targets[:, d], EquirectLookup(maps[scene])(dirs))
            assert np.array_equal(data.reference[:, d], EquirectLookup(maps[scene])(P))
    first, second = results
    for d, lab in enumerate(second.labels):  # the same datasets, however the files are listed
        c = first.labels.index(lab)
        assert np.array_equal(second.targets[:, d], first.targets[:, c])
        assert np.array_equal(second.reference[:, d], first.reference[:, c])


def test_a_file_of_a_scene_not_asked_for_fails_naming_the_file(files, tmp_path):
    maps, by_label = files
    odd = _write(tmp_path / "arch_N60_r0.npz", ("tilt", 0), maps)  # named for one scene, holds another
    with pytest.raises(ValueError, match=r"arch_N60_r0\.npz: scene 'tilt' has no map; maps given for \['lobe'\]"):
        load_sample_sets([by_label[("lobe", 0)], odd], {"lobe": maps["lobe"]}, RES)


def test_two_files_of_one_dataset_fail_naming_both(files, tmp_path):
    maps, by_label = files
    copy = _write(tmp_path / "copy.npz", ("lobe", 1), maps)
    with pytest.raises(ValueError, match=r"copy\.npz: dataset \('lobe', 1\) is also in .*1\.npz"):
        load_sample_sets([by_label[("lobe", 0)], by_label[("lobe", 1)], copy])


@pytest.mark.parametrize("field", ["scene", "n", "r"])
def test_a_file_that_does_not_name_its_dataset_fails_naming_file_and_field(tmp_path, field):
    path = _write(tmp_path / "anonymous.npz", ("lobe", 0), _maps(), **{field: None})
    with pytest.raises(ValueError, match=rf"anonymous\.npz: lacks field\(s\) \['{field}'\]"):
        load_sample_sets([path])


def test_a_file_whose_n_disagrees_with_its_directions_fails(tmp_path):
    path = _write(tmp_path / "short.npz", ("lobe", 0), _maps(), n=N + 1)
    with pytest.raises(ValueError, match=r"short\.npz: n = 61 but dirs \(60, 3\)"):
        read_sample_file(path)


def test_sample_files_of_another_n_fail(files, tmp_path):
    maps, by_label = files
    dirs, rot = sphere.rotated_fibonacci_set(N // 2, SEED, 1)
    other = _write(tmp_path / "half.npz", ("tilt", 1), maps, n=N // 2, dirs=dirs, rotation=rot,
                   values=EquirectLookup(maps["tilt"])(dirs))
    with pytest.raises(ValueError, match=r"half\.npz: 30 samples, expected 60"):
        load_sample_sets([by_label[("lobe", 0)], other])


def test_the_sample_fields_are_what_the_files_hold(files):
    _, by_label = files
    rec = read_sample_file(by_label[("tilt", 1)])
    assert set(rec) == set(SAMPLE_FIELDS)
    assert (rec["scene"], rec["n"], rec["r"]) == ("tilt", N, 1)


def test_each_dataset_carries_its_scene_scales_from_the_full_map(files):
    """clamp and log_floor of each dataset are gpcore.metrics.scene_scales of its scene's full map."""
    maps, by_label = files
    order = [("tilt", 1), ("lobe", 0), ("tilt", 0), ("lobe", 1)]
    data = load_sample_sets([by_label[lab] for lab in order], maps, RES, clamp_quantile=0.9, log_floor=0.05)
    for d, (scene, _) in enumerate(data.labels):
        want = scene_scales(maps[scene], 0.9, 0.05)
        assert data.clamp[d] == want.clamp and data.log_floor[d] == want.log_floor
    assert data.scales_by_scene() == {s: {"clamp": scene_scales(maps[s], 0.9, 0.05).clamp,
                                          "log_floor": scene_scales(maps[s], 0.9, 0.05).log_floor} for s in maps}
    # computed on the full map, not the eval grid: the same whatever the eval resolution
    coarse = load_sample_sets(list(by_label.values()), maps, {"width": 8, "height": 4}, clamp_quantile=0.9)
    assert coarse.scales_by_scene()["lobe"]["clamp"] == data.scales_by_scene()["lobe"]["clamp"]
    # a subset keeps each dataset's scales
    sub = data.subset([1, 2])
    assert np.array_equal(sub.clamp, data.clamp[[1, 2]]) and np.array_equal(sub.log_floor, data.log_floor[[1, 2]])


def test_a_scene_without_a_positive_median_has_no_log_rmse(files):
    """Its log floor is NaN in the datasets and None ("not applicable") in the scales; the others keep theirs."""
    maps, by_label = files
    dark = dict(maps, tilt=np.log(np.full_like(maps["tilt"], 0.01)))  # values that are logarithms
    data = load_sample_sets(list(by_label.values()), dark, RES)
    scales = data.scales_by_scene()
    assert scales["tilt"]["log_floor"] is None and scales["lobe"]["log_floor"] > 0
    tilt = [d for d, (s, _) in enumerate(data.labels) if s == "tilt"]
    assert np.isnan(data.log_floor[tilt]).all()
    with pytest.raises(ValueError, match="log_floor must be finite"):
        Datasets(data.X, data.targets, data.rotations, data.labels, data.eval_dirs, data.reference, data.weights,
                 data.clamp, np.full(len(data.labels), -1.0))
    with pytest.raises(ValueError, match="scene 'lobe': clamp_quantile must satisfy"):
        load_sample_sets(list(by_label.values()), maps, RES, clamp_quantile=0.4)


def test_the_files_of_degenerate_scenes_are_skipped_and_named(files, tmp_path):
    """A degenerate scene's files are left out by their stored scene (its map need not be given); skipping
    every scene is an error; the scene info files say which scenes are degenerate."""
    import json

    from gpstudy.datasets import degenerate_scenes, read_scene_info, require_learnable

    maps, by_label = files
    flat = {**maps, "flat": np.ones((16, 32))}
    paths = list(by_label.values()) + [_write(tmp_path / "f.npz", ("flat", 0), flat)]
    info = []
    for scene, reason in (("lobe", None), ("flat", "constant map (luminance 1)")):
        info.append(tmp_path / f"{scene}.json")
        info[-1].write_text(json.dumps({"scene": scene, "degenerate": reason is not None, "reason": reason}))
    skipped = degenerate_scenes(read_scene_info(info))
    assert skipped == {"flat": "constant map (luminance 1)"}
    data = load_sample_sets(paths, maps, RES, skip_scenes=skipped)
    assert sorted({s for s, _ in data.labels}) == ["lobe", "tilt"] and data.targets.shape[1] == 4
    with pytest.raises(ValueError, match="no dataset left"):
        load_sample_sets(paths[-1:], None, skip_scenes=skipped)
    with pytest.raises(ValueError, match=r"learning.figure4.scene: scene 'flat' is degenerate \(constant map"):
        require_learnable(info[1], "learning.figure4.scene")
    require_learnable(info[0], "learning.figure4.scene")  # not degenerate: nothing to say
    (tmp_path / "bad.json").write_text(json.dumps({"scene": "x"}))
    with pytest.raises(ValueError, match="bad.json: lacks field"):
        read_scene_info([tmp_path / "bad.json"])
