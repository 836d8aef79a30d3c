"""The GP setting of the SH study (issue 15, item 6): the sweep's argmin and rank, the per-scene MLE
summary from hand-made learning records, the per-scene search against run_study, the smoke outputs."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gpcore import kernels, sh
from gpreport import sh_setting_tables as tables
from gpreport.learning_records import read_learning_results
from gpstudy import sh_setting, sh_study
from snakemake_jobs import run_smoke_targets

ROOT = Path(__file__).resolve().parent.parent
PAPER = (1.5, 0.1)


# ----------------------------------------------------------------------------- rank and argmin
def test_rank_gives_the_argmin_and_ties_share_the_better_rank():
    er = np.array([[3.0, 1.0, 2.0], [1.0, 1.0, 9.0], [2.0, 5.0, 4.0]])  # (G = 3 settings, 3 cases)
    best, rank = tables.rank_settings(er)
    np.testing.assert_array_equal(best, [1, 0, 0])  # a tie (case 2) takes the first setting
    np.testing.assert_array_equal(rank, [[3, 1, 1], [1, 1, 3], [2, 3, 2]])


def _sweep(er_gp, er_ipi, er_own=None, settings=((1.5, 0.1), (1.9, 0.01))):
    """A hand-made sweep result: G settings x 1 n x 2 scenes x 1 degree."""
    out = {"n": np.array([1000]), "L": np.array([30]), "settings": np.array(settings, float),
           "er_gp": np.asarray(er_gp, float).reshape(len(settings), 1, 2, 1),
           "er_ipi": np.asarray(er_ipi, float).reshape(1, 2, 1)}
    if er_own is not None:
        out["er_own"] = np.asarray(er_own, float).reshape(1, 2, 1)
    return out


MLE = pd.DataFrame({"scene": ["rough", "smooth"], "value": [1.45, 1.85], "noise_ratio": [0.2, 0.003]})


def test_sweep_table_places_the_paper_setting_and_the_mle_one():
    # scene 'rough': the paper setting is best; scene 'smooth': it is 3x the best, and 1.5x IPI
    sw = _sweep([[0.006, 0.03], [0.009, 0.01]], [0.01, 0.02], er_own=[0.007, 0.012])
    t = tables.sweep_table(sw, ["rough", "smooth"], PAPER, MLE)
    paper = t[t["setting"] == "paper"].set_index("scene")
    assert paper.loc["rough", "rank"] == 1 and paper.loc["rough", "is_best"]
    assert paper.loc["smooth", "rank"] == 2 and not paper.loc["smooth", "is_best"]
    assert paper.loc["smooth", "over_best"] == pytest.approx(3.0)
    assert paper.loc["smooth", "ratio_gp_ipi"] == pytest.approx(1.5)
    best = t[t["is_best"]].set_index("scene")
    assert best.loc["smooth", "value"] == 1.9 and best.loc["smooth", "noise_ratio"] == 0.01
    mle = t[t["setting"] == "mle"].set_index("scene")
    assert mle.loc["rough", "rank"] == 2 and mle.loc["smooth", "rank"] == 2  # between the two swept ones
    assert mle.loc["smooth", "value"] == 1.85 and mle.loc["smooth", "over_best"] == pytest.approx(1.2)
    summary = tables.sweep_summary(t).set_index("scene")
    assert summary.loc["smooth", "paper rank"] == "2 of 2" and summary.loc["smooth", "best setting"] == "sg=1.9, sn'=0.01"


def test_the_paper_setting_must_be_swept_once():
    with pytest.raises(ValueError, match="exactly once"):
        tables.sweep_table(_sweep([[1, 1], [2, 2]], [1, 1], settings=((1.2, 0.1), (1.9, 0.01))), ["a", "b"], PAPER, MLE)


def test_setting_grid_adds_the_paper_setting_once_and_sorts():
    grid = sh_setting.setting_grid([1.9, 1.2], [0.01], include=[PAPER, (1.2, 0.01)])
    np.testing.assert_array_equal(grid, [[1.2, 0.01], [1.5, 0.1], [1.9, 0.01]])
    with pytest.raises(ValueError, match="noise ratios >= 0"):
        sh_setting.setting_grid([1.5], [-0.1])


# ----------------------------------------------------------------------------- the MLE summary
def _rec(scene, n, r, value, sn, kernel="kgd", crit="mle", statuses=("interior", "interior")):
    param = "sg" if kernel == "kgd" else "ls"
    return {"kernel": kernel, "n": n, "scene": scene, "r": r, "criterion": crit, "param": param, "value": value,
            "noise_ratio": sn, "objective": -100.0, "log_likelihood": -100.0, "white_noise_gain": 10.0,
            "white_noise": False, "status": {param: statuses[0], "noise_ratio": statuses[1]},
            "near_optimal": {param: [value, value], "noise_ratio": [sn, sn]},
            "near_optimal_points": 1, "rmse": 0.5, "rmse_sa": 0.4}


def test_mle_settings_take_the_censored_median_of_the_optima(tmp_path):
    recs = [
        # scene a: sg 1.4, 1.5, 1.6 and 1.99 on the upper bound (entered at it), 0.7 unidentified (left out);
        # sn' 0.3, 0.1, 0.2, 0.05 and an unidentified 5.0
        _rec("a", 500, 0, 1.4, 0.3), _rec("a", 500, 1, 1.5, 0.1), _rec("a", 1000, 0, 1.6, 0.2),
        _rec("a", 1000, 1, 1.99, 0.05, statuses=("upper", "interior")),
        _rec("a", 2000, 0, 0.7, 5.0, statuses=("unidentified", "unidentified")),
        # scene b: every noise ratio on the lower bound -> a median that is only a bound ("at most"), said so
        _rec("b", 500, 0, 1.8, 0.001, statuses=("interior", "lower")),
        _rec("b", 1000, 0, 1.9, 0.001, statuses=("interior", "lower")),
        # scene c: every noise ratio unidentified -> the median of all of them, said so
        _rec("c", 500, 0, 1.5, 0.4, statuses=("interior", "unidentified")),
        _rec("c", 1000, 0, 1.5, 0.6, statuses=("interior", "unidentified")),
        # neither the RMSE criterion nor another kernel enters
        _rec("a", 500, 0, 1.0, 2.0, crit="rmse"), _rec("a", 500, 0, 0.4, 2.0, kernel="kp0"),
    ]
    path = tmp_path / "learn.json"
    path.write_text(json.dumps({"meta": {}, "records": recs}))
    out = tables.mle_settings(read_learning_results([path]), "kgd", ["b", "a", "c"]).set_index("scene")
    assert list(out.index) == ["b", "a", "c"]
    assert out.loc["a", "value"] == pytest.approx(1.55) and out.loc["a", "value_used"] == 4
    assert out.loc["a", "value_from"] == "median (1 at the upper bound, entered at it)"
    assert out.loc["a", "noise_ratio"] == pytest.approx(0.15) and out.loc["a", "noise_ratio_used"] == 4
    assert out.loc["a", "records"] == 5 and out.loc["a", "learning_n"] == "500 1000 2000"
    assert out.loc["b", "value"] == pytest.approx(1.85) and out.loc["b", "value_from"] == "median"
    assert out.loc["b", "noise_ratio"] == pytest.approx(0.001)
    assert out.loc["b", "noise_ratio_from"] == ("median (2 at the lower bound, entered at it); "
                                                "a bound: at most the true median")
    assert out.loc["c", "noise_ratio"] == pytest.approx(0.5) and out.loc["c", "noise_ratio_used"] == 0
    assert out.loc["c", "noise_ratio_from"].startswith("all unidentified")
    with pytest.raises(ValueError, match="scene 'd'"):
        tables.mle_settings(read_learning_results([path]), "kgd", ["a", "d"])
    # the CSV round trip the rules use
    csv = tmp_path / "learned.csv"
    out.reset_index().to_csv(csv, index=False)
    np.testing.assert_allclose(sh_setting.learned_settings(csv, ["a", "b"]), [[1.55, 0.15], [1.85, 0.001]])
    with pytest.raises(ValueError, match=r"no learned setting for scene\(s\) \['d'\]"):
        sh_setting.learned_settings(csv, ["d"])


# ----------------------------------------------------------------------------- the study parts
def _band_limited(seed, band=4, lmax=6):
    c = np.zeros((lmax + 1) ** 2)
    c[: (band + 1) ** 2] = np.random.default_rng(seed).normal(size=(band + 1) ** 2)
    c[0] = 5.0
    return c, lambda d: sh.evaluate(c[: (band + 1) ** 2], d)


@pytest.fixture(scope="module")
def toy():
    (c1, f1), (c2, f2) = _band_limited(3), _band_limited(4)
    return sh_study.SHStudy(kernels.make("kgd", sg=1.5), 0.1, 6, sh_study.rotation_angles(2, 3), [f1, f2],
                            np.stack([c1, c2], axis=1), 1e-4)


def test_search_at_degrees_agrees_with_run_study_there(toy):
    full = sh_study.run_study(toy, 20, 300, 0.15, [1e-3, 1e-2], degrees=[3, 6])
    part = sh_setting.search_gp(toy, 20, 300, 0.15, [1e-3, 1e-2], [3, 6, 99])
    j = [2, 5]
    np.testing.assert_array_equal(part["n_needed"][0][:, j], full["n_needed"][0][:, j])  # the GP's n
    for m in (0, 1):  # GP's and IPI's Er at the GP's n
        np.testing.assert_allclose(part["er_at_gp_n"][m][:, j], full["er_at_gp_n"][m][:, j], rtol=1e-12)
    assert (part["status"][0][:, [0, 1, 3, 4]] == 3).all() and (part["status"][1:] == 3).all()
    assert (part["status"][0][:, j] == 0).any()
    stacked = sh_setting.stack_scenes([part, part])
    assert stacked["n_needed"].shape == (3, 4, 6, 2) and "er_gp_ipi_1" in stacked
    with pytest.raises(ValueError, match="lattice differs"):
        sh_setting.stack_scenes([part, sh_setting.search_gp(toy, 20, 200, 0.15, [1e-2], [3])])


def test_sweep_matches_direct_evaluations(toy):
    settings = sh_setting.setting_grid([1.5, 1.9], [0.01], include=[PAPER])
    own = np.array([[1.7, 0.05], [1.3, 0.2]])
    sw = sh_setting.sweep(toy, settings, [40, 80], [2, 6], own=own)
    assert sw["er_gp"].shape == (3, 2, 2, 2) and sw["er_own"].shape == (2, 2, 2)
    np.testing.assert_allclose(sw["er_gp"][1, 1], toy.evaluate(80, ("gp",))[0][:, [1, 5]], rtol=1e-10)  # (1.5, 0.1)
    np.testing.assert_allclose(sw["er_ipi"][0], toy.evaluate(40, ("ipi",))[0][:, [1, 5]], rtol=1e-12)
    alone = sh_setting.with_setting(toy, kernels.make("kgd", sg=1.3), 0.2, scenes=[1])
    np.testing.assert_allclose(sw["er_own"][0, 1], alone.evaluate(40, ("gp",))[0][0, [1, 5]], rtol=1e-10)
    both = sh_setting.with_setting(toy, kernels.make("kgd", sg=1.3), 0.2)  # one column does not see the other
    np.testing.assert_allclose(both.evaluate(40, ("gp",))[0][1, [1, 5]], sw["er_own"][0, 1], rtol=1e-8)


# ----------------------------------------------------------------------------- the smoke workflow
@pytest.mark.workflow
def test_smoke_workflow_writes_the_setting_report(tmp_path):
    targets = ["reports/sh_setting.csv", "reports/sh_setting.md", "reports/sh_setting.png"]
    run_smoke_targets(ROOT, tmp_path, targets)
    t = pd.read_csv(tmp_path / "reports/sh_setting.csv")
    scenes = ["arch", "studio", "sun_sky"]
    assert set(t["part"]) == {"setting", "sweep", "figure6"}
    sweep = t[t["part"] == "sweep"]
    # smoke sweep: sg {1.5, 1.9} x sn' {0.01, 0.1} (holds the paper's 1.5 / 0.1), n {50, 100}, L {2, 4, 8}
    assert (sweep["settings_swept"] == 4).all() and sorted(sweep["n"].unique()) == [50, 100]
    per_case = sweep.groupby(["scene", "L", "n"])
    assert per_case.ngroups == 3 * 2 * 3
    assert (per_case["is_best"].sum() == 1).all() and (per_case["setting"].apply(lambda s: (s == "paper").sum()) == 1).all()
    assert (per_case["setting"].apply(lambda s: (s == "mle").sum()) == 1).all()
    swept = sweep[sweep["setting"] != "mle"]  # the MLE setting is not swept: it may beat the best swept one
    assert (swept["over_best"] >= 1 - 1e-12).all() and (sweep["er_gp"] > 0).all() and (sweep["er_ipi"] > 0).all()
    low = swept.groupby(["scene", "L", "n"])["er_gp"].min()
    mle_rows = sweep[sweep["setting"] == "mle"].set_index(["scene", "L", "n"])
    np.testing.assert_allclose(mle_rows["over_best"], mle_rows["er_gp"] / low.loc[mle_rows.index], rtol=1e-12)
    fig6 = t[t["part"] == "figure6"]
    assert set(fig6["setting"]) == {"paper", "mle"} and set(fig6["scene"]) == set(scenes)
    assert set(t.loc[t["part"] == "setting", "scene"]) == set(scenes)
    text = (tmp_path / "reports/sh_setting.md").read_text()
    assert "Per-scene MLE setting" in text and "paper rank" in text
    for rule in ("sh_setting_learned", "sh_setting_search", "sh_setting_sweep", "sh_setting"):
        assert list((tmp_path / "results/benchmarks" / rule).glob("*.tsv")), rule


def test_with_setting_keeps_the_stacked_lookup_of_the_same_scenes_and_rebuilds_it_for_others():
    from gpcore.equirect import EquirectLookup
    from gpstudy import sh_study

    rng = np.random.default_rng(0)
    lookups = [EquirectLookup(rng.random((8, 16))) for _ in range(3)]
    study = sh_study.SHStudy(kernels.make("kgd", sg=1.5), 0.1, 3, sh_study.rotation_angles(0, 2), lookups,
                             np.ones((16, 3)), 1e-4)
    assert sh_setting.with_setting(study, study.kernel, 0.01).stacked is study.stacked
    one = sh_setting.with_setting(study, study.kernel, 0.01, scenes=[1])
    assert one.stacked.image.shape == (8, 16, 1)
    np.testing.assert_array_equal(one.stacked.image[..., 0], lookups[1].image)
