"""intent.study.family and intent.study.seeds: the family of simulated worlds (report 10) and
the training-seed spread -- their mechanisms on hand-made inputs; no claim's verdict is
asserted (the notebook tests run the family itself, quick)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from intent import evaluate
from intent.dataset import load_dataset
from intent.simulate import ROBOT_NOISE, TrackerNoise, scenario_noise
from intent.simulate.assumptions import family_design, read_by, worlds_with
from intent.study import family, family_claims, seeds, worlds
from intent.study.data import load_data


def test_family_protocol_quick_replaces_only_the_full_defaults():
    full, quick = family.FAMILY_PROTOCOL[False], family.FAMILY_PROTOCOL[True]
    assert family.family_protocol(False) == full
    # the notebook's literals are the full defaults: quick mode turns them into its own sizes
    assert family.family_protocol(True, n_worlds=full.n_worlds, n_folds=full.n_folds) == quick
    # a value set by hand is kept in either mode
    assert family.family_protocol(True, n_worlds=5).n_worlds == 5
    assert family.family_protocol(False, coffee_sequences=120).coffee_sequences == 120
    assert family.family_protocol(False, models=["lc"]).models == ("lc",)
    with pytest.raises(KeyError, match="n_world.*the fields are"):
        family.family_protocol(False, n_world=3)


def test_robots_keep_their_switched_off_artefacts_and_take_the_rest():
    t = TrackerNoise(pos_sigma_per_m=0.011, flip_rate_hz=0.04, id_switch_rate_hz=0.009,
                     close_switch_rate_hz=0.03)
    assert scenario_noise("coffee", t) == t
    for robot in ("waiter", "info"):
        n = scenario_noise(robot, t)
        assert n.pos_sigma_per_m == 0.011 and n.flip_rate_hz == 0.04
        assert n.id_switch_rate_hz == n.loss_rate_hz == n.close_switch_rate_hz == 0.0
        assert scenario_noise(robot) == ROBOT_NOISE     # the default is the robots' tracker
    with pytest.raises(ValueError, match="TrackerNoise"):
        scenario_noise("waiter", {"pos_sigma_per_m": 0.01})


@pytest.mark.slow
def test_a_world_changes_the_simulated_data_and_refuses_a_recording(tmp_path):
    slow = worlds_with({"coffee_walking_speed": 1.2})
    fast = worlds_with({"coffee_walking_speed": 1.5})
    a = load_dataset("coffee", seed=3, n_sequences=40, worlds=slow)
    b = load_dataset("coffee", seed=3, n_sequences=40, worlds=fast)
    default = load_dataset("coffee", seed=3, n_sequences=40)
    same = load_dataset("coffee", seed=3, n_sequences=40, worlds=worlds_with({}))
    pd.testing.assert_frame_equal(default.tracks, same.tracks)   # the default world is default
    assert not a.tracks[["x", "y"]].equals(b.tracks[["x", "y"]])
    csv = tmp_path / "rec.csv"
    pd.DataFrame({"track_id": [1, 1], "t": [0.0, 0.1], "x": [2.0, 2.0], "y": [0.0, 0.0]}).to_csv(
        csv, index=False)
    with pytest.raises(ValueError, match="worlds= sets a simulated world.*recording"):
        load_dataset(str(csv), worlds=slow)


def test_load_data_keys_the_cache_by_the_world(tmp_path, monkeypatch):
    monkeypatch.setattr("intent.study.data.CACHE_DIR", tmp_path)
    w = worlds_with({"coffee_stay_min": 8.0})
    a = load_data("waiter", seed=1, n_sequences=20, worlds=w)
    b = load_data("waiter", seed=1, n_sequences=20, worlds=worlds_with(
        {"waiter_take_delay": 1.2}))
    again = load_data("waiter", seed=1, n_sequences=20, worlds=w)
    pd.testing.assert_frame_equal(a.labelled.samples, again.labelled.samples)
    # the take delay moves the interaction, so the positive sequences end elsewhere
    assert not a.labelled.samples.equals(b.labelled.samples)


@pytest.mark.slow
def test_a_named_estimator_keeps_its_name_in_the_grid(tmp_path, monkeypatch):
    """Two estimators of one class (an RF and an MLP with their own settings) as (name,
    estimator) pairs: each keeps its own key, where bare estimators would share their class's."""
    from intent.models import make_model
    monkeypatch.setattr("intent.study.data.CACHE_DIR", tmp_path)
    lab = load_data("coffee", seed=2, n_sequences=40).labelled
    models = [("lc", make_model("lc", seed=0)),
              ("rf", make_model("rf", seed=0, max_train_samples=2000))]
    preds = evaluate.ablation_predictions(lab, models, ["f1"], n_folds=2, seed=0, cache=False)
    assert set(preds) == {("lc", "f1"), ("rf", "f1")}
    assert not np.allclose(preds[("lc", "f1")]["proba"], preds[("rf", "f1")]["proba"])


def test_worker_fit_records_join_the_census():
    before = len(evaluate.fit_records())
    rec = dict(what="ablation fits", model="LSTMClassifier", cached=False, epochs=12,
               hit_cap=False, fit_seconds=2.0, cpu_seconds=2.5, steps=100)
    s0 = evaluate.cache_stats()
    evaluate.merge_fit_records([rec, {**rec, "cached": True}], step_prefix="family ",
                               cache_counts={"fits_run": 1, "fits_cached": 1})
    assert len(evaluate.fit_records()) == before + 2
    row = next(r for r in evaluate.fit_census() if r["step"] == "family ablation fits")
    assert row["fits"] >= 2 and row["from_cache"] >= 1 and row["cpu_seconds"] >= 5.0
    s1 = evaluate.cache_stats()
    assert s1["fits_run"] == s0["fits_run"] + 1 and s1["fits_cached"] == s0["fits_cached"] + 1


def _fake_family(n=10, statistic=None, verdicts=None, claim=("A", "03-per-bin-auroc"),
                 world0=((1000, "fails", 0.0),)):
    """A family of ``n`` worlds with made-up readings: ``claim`` (id, notebook) on both views,
    claim "8" (not run in the worlds) on the paper's view only; world 0 once per ``world0``
    record (training seed, verdict, statistic)."""
    design = family_design(n, seed=0)
    rng = np.random.default_rng(0)
    stat = statistic(design) if statistic else rng.normal(size=n)
    verdicts = verdicts or ["holds"] * (n // 2) + ["fails"] * (n - n // 2)
    cid, nb = claim
    worlds = [{"world": 0, "values": {}, "sim_seed": 1000, "train_seed": t, "seconds": 1.0,
               "numbers": {}, "readings": [
                   dict(id=cid, claim="a claim", notebook=nb, view=v, verdict=verdict,
                        statistic=st, measured_text="", why="")
                   for v in ("paper", "anticipation")]} for t, verdict, st in world0]
    for i, w in enumerate(design.index):
        rd = [dict(id=cid, claim="a claim", notebook=nb, view="paper",
                   verdict=verdicts[i], statistic=float(stat[i]), measured_text="", why=""),
              dict(id=cid, claim="a claim", notebook=nb, view="anticipation",
                   verdict="not informative", statistic=float(rng.normal()),
                   measured_text="", why=""),
              dict(id="8", claim="ssl", notebook="05-ssl-days", view="paper",
                   verdict="not available", statistic=float("nan"), measured_text="",
                   why=family.NOT_IN_FAMILY["8"])]
        worlds.append({"world": int(w), "values": {}, "sim_seed": 1, "train_seed": 1,
                       "seconds": 1.0, "numbers": {}, "readings": rd})
    return {"design": design, "worlds": worlds, "protocol": {}, "seconds": 1.0}


def test_claims_over_worlds_counts_and_names_what_decides_a_claim():
    fam = _fake_family(statistic=lambda d: 2.0 * d["coffee_brush_fraction"].to_numpy())
    s = family.claims_over_worlds(fam, n_perm=500)
    a = s["A"]
    assert a["group"] == "sample level" and a["scenarios"] == ["coffee"]
    assert a["default_world"]["verdicts"] == ["fails"] and a["default_world"]["seeds"] == [1000]
    assert {k: a["worlds"][k] for k in ("n", "holds", "fails", "not informative",
                                         "not available")} == \
        {"n": 10, "holds": 5, "fails": 5, "not informative": 0, "not available": 0}
    name, rho, p, q = a["worlds"]["decided_by"]
    assert name == "coffee_brush_fraction" and rho == pytest.approx(1.0) and p < 0.05
    # one test only (the other views never turn): BH leaves its p as it is
    assert q == pytest.approx(p)
    assert a["worlds"]["decided_test"]["candidates"] == len(read_by("coffee"))
    # the view before arrival has its own counts; not informative in every world, its verdict
    # never turns: nothing is tested, whatever its statistic does
    assert a["anticipation"]["worlds"]["not informative"] == 10
    assert a["anticipation"]["worlds"]["decided_by"] == "none"
    assert "never turns" in a["anticipation"]["worlds"]["decided_test"]["why"]
    assert s["8"]["worlds"]["not available"] == 10 and s["8"]["not_computed"]
    assert s["8"]["anticipation"] is None
    # world 0 is the reference, not one of the N
    assert a["worlds"]["n"] == len(fam["design"])


def test_claims_over_worlds_says_none_for_noise():
    s = family.claims_over_worlds(_fake_family(), n_perm=500)
    assert s["A"]["worlds"]["decided_by"] == "none"


def test_attach_worlds_puts_the_counts_on_both_views_of_claims_json():
    s = family.claims_over_worlds(_fake_family(), n_perm=200)
    rows = [{"id": "A", "anticipation": {"verdict": "fails"}},
            {"id": "8", "anticipation": None}, {"id": "Z", "anticipation": None}]
    worlds.attach_worlds(rows, {"claims": s})
    assert rows[0]["worlds"]["n"] == 10 and rows[0]["anticipation"]["worlds"]["n"] == 10
    assert rows[1]["worlds_not_computed"].startswith("the SSL days")
    assert rows[2]["worlds"] is None           # a claim the family did not read
    worlds.attach_worlds(rows, None)           # report 10 did not run
    assert rows[0]["worlds"] is None and rows[0]["anticipation"]["worlds"] is None


def test_worlds_text():
    w = {"n": 8, "holds": 3, "not informative": 1, "fails": 4, "not available": 0,
         "decided_by": ["coffee_mingler_min_d", -0.81, 0.004, 0.03]}
    assert worlds.worlds_text(w) == ("holds in 3 of 8 worlds (95% CI 0.09-0.76; not "
                                     "informative 1, fails 4); decided by coffee_mingler_min_d "
                                     "(rho -0.81, p 0.004, q 0.030)")
    assert worlds.worlds_text({**w, "decided_by": "none"}).endswith("fails 4)")
    # 8 of 8 is not "always": its interval reaches down to 0.63
    assert worlds.worlds_text({"n": 8, "holds": 8}) == "holds in 8 of 8 worlds (95% CI 0.63-1.00)"
    assert worlds.worlds_text(None) == ""


def test_claim_readings_mark_what_the_family_does_not_run():
    rows = family.claim_readings({})            # no headline: every claim not available
    ids = {r["id"] for r in rows}
    assert {"8", "8b", "1", "15"} <= ids
    ssl = [r for r in rows if r["id"] in family.NOT_IN_FAMILY]
    assert ssl and all(r["verdict"] == "not available" and "SSL" in r["why"] for r in ssl)
    assert {(r["id"], r["view"]) for r in ssl} == {(c, v) for c in family.NOT_IN_FAMILY
                                                   for v in ("paper", "anticipation")}
    assert all(np.isnan(r["statistic"]) for r in rows)


def test_statistic_is_a_number_or_nan():
    assert family._statistic(0.7) == 0.7 and family._statistic(True) == 1.0
    assert np.isnan(family._statistic(None)) and np.isnan(family._statistic([1, 2]))
    assert np.isnan(family._statistic(float("inf")))


@pytest.mark.slow
def test_training_seed_spread_moves_a_seeded_model_and_not_a_deterministic_one(tmp_path,
                                                                                monkeypatch):
    monkeypatch.setattr("intent.study.data.CACHE_DIR", tmp_path)
    data = load_data("coffee", seed=2, n_sequences=60)
    sp = seeds.training_seed_spread(data, seeds=(0, 1), configs=(("lc", "f1"), ("rf", "f1")),
                                    n_folds=2, fold_seed=0)
    assert len(sp) == 4 and set(sp["seed"]) == {0, 1}
    summ = seeds.spread_summary(sp)
    lc = summ.loc[("lc", "f1", "mean_bin_auroc")]
    rf = summ.loc[("rf", "f1", "mean_bin_auroc")]
    assert lc["range"] == pytest.approx(0.0, abs=1e-12)     # logistic regression: no seed
    assert rf["range"] > 0 and rf["seeds"] == 2             # a forest: the seed matters
    assert rf["sd"] == pytest.approx(rf["range"] / np.sqrt(2))


def test_world_table_and_over_worlds_table_read_the_records():
    fam = _fake_family()
    s = family.claims_over_worlds(fam, n_perm=100)
    wt = family.world_table(fam)
    assert list(wt.index) == list(range(0, 11)) and wt.loc[1, "holds (paper)"] == 1
    tab = family.over_worlds_table(s, {"A": {"verdict": "holds",
                                             "anticipation": {"verdict": "fails"}}})
    assert tab.loc["A", "main run"] == "holds"
    assert tab.loc["A", "world 0"] == "holds in 0 of 1 seeds (fails 1); statistic 0.000-0.000"
    assert tab.loc["A", "paper: holds / NI / fails / NA of N"] == "5 / 0 / 5 / 0 of 10"
    assert tab.loc["A", "paper: holds, k of N (95% CI)"] == "5 of 10 (95% CI 0.19-0.81)"
    assert tab.loc["A", "main run before arrival"] == "fails"
    assert tab.loc["8", "before arrival: holds / NI / fails / NA of N"] == "no reading"
    assert dataclasses.is_dataclass(family.FAMILY_PROTOCOL[False])


def test_the_worlds_figures_draw_the_counts_and_what_decides():
    import matplotlib
    matplotlib.use("Agg")
    from intent.study import plots
    fam = _fake_family(statistic=lambda d: d["coffee_brush_fraction"].to_numpy())
    s = family.claims_over_worlds(fam, n_perm=200)
    fig = plots.world_figures.claims_over_worlds(s, "sample level", {"A": {"verdict": "holds"}})
    bars = [p for ax in fig.axes for p in ax.patches]
    # claim A: holds 5 + fails 5 on the paper's view, 10 not informative before arrival
    assert sorted(round(b.get_width()) for b in bars) == [5, 5, 10]
    assert any(t.get_text() == "main: holds" for t in fig.axes[0].texts)
    fig = plots.world_figures.decided_by(family.readings_table(fam), fam["design"], s)
    assert len([ax for ax in fig.axes if ax.collections]) == 1
    assert "coffee_brush_fraction" in fig.axes[0].get_xlabel()
    none = plots.world_figures.decided_by(family.readings_table(fam), fam["design"].iloc[:3],
                                   {"A": {"worlds": {"decided_by": "none"}}})
    assert "at least 4 are needed" in none.axes[0].texts[0].get_text()
    sp = pd.DataFrame({"model": ["lstm"] * 3, "feature_set": ["f5"] * 3, "seed": [0, 1, 2],
                       "mean_bin_auroc": [0.80, 0.81, 0.83], "sequence_auroc": [0.9] * 3,
                       "pooled_auroc": [0.9] * 3})
    fig = plots.world_figures.seed_spread(sp, {"lstm_f5": 0.80})
    xs = sorted(x for c in fig.axes[0].collections for x in c.get_offsets()[:, 0])
    assert xs == pytest.approx([0.80, 0.80, 0.81, 0.83])      # three seeds and the main run


@pytest.mark.slow
def test_seed_spread_study_runs_one_task_per_seed_and_model_and_orders_the_rows(tmp_path,
                                                                              monkeypatch):
    """Report 03's spread: the tasks of every (model, seed), the rows by seed then
    configuration, the same numbers as training_seed_spread; the crosses of its figure read
    the ablation table's mean per-bin AUROC."""
    monkeypatch.setattr("intent.study.data.CACHE_DIR", tmp_path)
    cfg = (("rf", "f1"), ("lc", "f1"))
    sp = seeds.seed_spread_study("coffee", n_sequences=60, seeds=(0, 1), n_folds=2,
                                 fold_seed=2, configs=cfg, n_jobs=1)
    assert list(zip(sp["seed"], sp["model"])) == [(0, "rf"), (0, "lc"), (1, "rf"), (1, "lc")]
    data = load_data("coffee", seed=2, n_sequences=60)
    ref = seeds.training_seed_spread(data, seeds=(0, 1), configs=cfg, n_folds=2, fold_seed=2)
    key = ["model", "feature_set", "seed"]
    pd.testing.assert_frame_equal(sp.sort_values(key).reset_index(drop=True),
                                  ref.sort_values(key).reset_index(drop=True))
    h = seeds.headline_spread(sp)
    assert h["seeds"] == [0, 1] and h["mean_bin_auroc_max_range"] >= 0
    table = pd.DataFrame({"model": ["lstm", "lstm"], "feature_set": ["f5", "f5"],
                          "metric": ["mean_bin_auroc", "pooled_auroc"], "value": [0.8, 0.9]})
    assert seeds.spread_reference(table) == {"lstm_f5": 0.8}


def _toy_task(n_jobs=None):
    """A task as run_in_workers takes them: one fit record in its process's census."""
    from intent.models import fit_cache

    fit_cache.FIT_LOG.append({"what": "toy fits", "model": "Toy", "cached": False, "epochs": 0,
                              "hit_cap": None, "fit_seconds": 0.0, "cpu_seconds": 0.0,
                              "steps": 0})
    return {"value": 1, "fit_records": [], "cache_counts": {}}


def test_tasks_run_in_this_process_are_named_as_a_workers_would_be():
    from intent import evaluate
    from intent.study.seeds import run_in_workers

    start = evaluate.snapshot()
    out = run_in_workers([(_toy_task, {})], n_jobs=1, step_prefix="family ")
    assert out == [{"value": 1}]
    assert [r["what"] for r in evaluate.records_since(start)] == ["family toy fits"]


def test_what_decides_a_claim_is_sought_only_among_what_its_scenario_reads():
    """A coffee claim whose statistic follows a waiter parameter: a test over every column
    names it; the family does not (the coffee room never reads it). The same statistic on the
    waiter's claim 9 is named."""
    follow = lambda d: d["waiter_take_delay"].to_numpy()      # noqa: E731
    fam = _fake_family(statistic=follow)
    design = fam["design"].drop(columns=["sim_seed", "train_seed"])
    assert worlds.decided_by(design, follow(design), n_perm=300)[0] == "waiter_take_delay"
    coffee = family.claims_over_worlds(fam, n_perm=300)["A"]["worlds"]
    assert coffee["decided_by"] == "none"
    assert coffee["decided_test"]["name"] != "waiter_take_delay"
    waiter = family.claims_over_worlds(_fake_family(statistic=follow,
                                                    claim=("9", "06-robot-scenarios")),
                                       n_perm=300)["9"]
    assert waiter["scenarios"] == ["waiter"]
    assert waiter["worlds"]["decided_by"][0] == "waiter_take_delay"
    assert waiter["worlds"]["decided_test"]["candidates"] == len(read_by("waiter")) == 5
    assert family_claims.claim_scenarios("17", "04-sequence-level") == ("coffee", "waiter",
                                                                        "info")
    assert family_claims.claim_scenarios("10", "06-robot-scenarios") == ("waiter", "info")


def test_a_claim_that_never_turns_has_no_deciding_assumption():
    follow = lambda d: d["coffee_brush_fraction"].to_numpy()    # noqa: E731
    turns = family.claims_over_worlds(_fake_family(statistic=follow), n_perm=300)["A"]
    assert turns["worlds"]["decided_by"][0] == "coffee_brush_fraction"
    never = family.claims_over_worlds(_fake_family(statistic=follow, verdicts=["holds"] * 10),
                                      n_perm=300)["A"]["worlds"]
    assert never["holds"] == 10 and never["decided_by"] == "none"
    assert never["decided_test"] == {"why": "its verdict never turns: holds in every world "
                                            "judged"}


def test_clopper_pearson_intervals_beside_every_count():
    w = worlds.verdicts_over_worlds(["holds"] * 5 + ["fails"] * 5)
    assert w["holds_ci"] == pytest.approx([0.1871, 0.8129], abs=1e-4)
    fam = _fake_family(verdicts=["holds"] * 10)
    h = family.headline_worlds(fam, family.claims_over_worlds(fam, n_perm=100))
    assert h["claims"]["A"]["worlds"]["holds_ci"] == pytest.approx([0.6915, 1.0], abs=1e-4)
    assert h["summary"]["claims holding in every world"] == "A"
    assert h["summary"]["95% CI of the share where a claim holds in every world"] == \
        "0.69-1.00"


def test_per_world_records_every_reading_for_the_audit():
    fam = _fake_family(world0=((0, "holds", 0.8), (1, "fails", 0.7)))
    h = family.headline_worlds(fam, family.claims_over_worlds(fam, n_perm=100))
    pw = h["per_world"]
    assert len(pw) == sum(len(w["readings"]) for w in fam["worlds"]) == 2 * 2 + 10 * 3
    assert pw[0] == {"world": 0, "train_seed": 0, "claim": "A", "view": "paper",
                     "statistic": 0.8, "verdict": "holds"}
    w3 = [r for r in pw if r["world"] == 3 and r["claim"] == "A" and r["view"] == "paper"]
    assert w3 == [{"world": 3, "train_seed": 1, "claim": "A", "view": "paper",
                   "statistic": fam["worlds"][4]["readings"][0]["statistic"],
                   "verdict": "holds"}]
    ssl = [r for r in pw if r["claim"] == "8"]
    assert len(ssl) == 10 and all(r["statistic"] is None for r in ssl)   # NaN: not a number


def test_world_0_over_its_training_seeds():
    fam = _fake_family(world0=((2, "fails", 0.78), (0, "holds", 0.80), (1, "holds", 0.83)))
    a = family.claims_over_worlds(fam, n_perm=100)["A"]
    d = a["default_world"]
    assert d["seeds"] == [0, 1, 2] and d["verdicts"] == ["holds", "holds", "fails"]
    assert (d["n"], d["holds"]) == (3, 2)
    assert d["statistic_spread"] == pytest.approx([0.78, 0.83])
    assert family_claims.seeds_text(d) == "holds in 2 of 3 seeds (fails 1); statistic " \
                                          "0.780-0.830"
    # world 0 is not one of the N worlds whatever its seeds
    assert a["worlds"]["n"] == 10
    assert family_claims.default_world(pd.DataFrame()) == "not run"


def test_the_family_runs_world_0_once_per_reference_seed(monkeypatch):
    got = []
    monkeypatch.setattr(family, "run_in_workers",
                        lambda tasks, n_jobs, step_prefix: got.extend(tasks) or [])
    p = family.family_protocol(False, n_worlds=3, reference_seeds=3)
    family.family_study(p, seed=5)
    runs = [(kw["world"], kw["sim_seed"], kw["train_seed"]) for _, kw in got]
    assert runs[:3] == [(0, 5, 5), (0, 5, 6), (0, 5, 7)] and [r[0] for r in runs[3:]] == [1, 2, 3]
    got.clear()
    family.family_study(family.family_protocol(False, n_worlds=3, reference_seeds=0), seed=5)
    assert [kw["world"] for _, kw in got] == [1, 2, 3]           # world 0 off
    assert family.FAMILY_PROTOCOL[False].reference_seeds == 5
    assert family.FAMILY_PROTOCOL[True].reference_seeds == 2


def test_a_deciding_assumption_comes_with_the_value_where_the_verdict_flips():
    d = family_design(12, seed=0)
    b = d["coffee_brush_fraction"].to_numpy()
    verdicts = list(np.where(b > 0.25, "holds", "fails"))
    fam = _fake_family(n=12, statistic=lambda d: d["coffee_brush_fraction"].to_numpy(),
                       verdicts=verdicts)
    s = family.claims_over_worlds(fam, n_perm=300, n_boot_flip=100)
    w = s["A"]["worlds"]
    assert w["decided_by"][0] == "coffee_brush_fraction"
    flip = w["decided_test"]["flip"]
    gap = (b[b <= 0.25].max(), b[b > 0.25].min())        # the worlds on either side
    assert gap[0] - 0.03 <= flip["at"] <= gap[1] + 0.03 and flip["holds_when"] == "above"
    text = family.over_worlds_table(s).loc["A", "paper: decided by"]
    assert text.startswith("coffee_brush_fraction (rho +1.00") and "flips at" in text


def test_the_family_judges_a_claim_only_where_world_0_gives_the_main_verdict():
    from intent.study.family_claims import protocol_validity

    w0 = {"verdicts": ["holds", "holds", "fails", "holds", "fails"], "n": 5}
    assert protocol_validity(w0, "holds")["valid"] is True
    bad = protocol_validity(w0, "fails")
    assert bad["valid"] is False and bad["text"] == ("not judged in the family: world 0 gives "
                                                     "the main run's verdict (fails) in 2 of "
                                                     "5 seeds")
    # a tie is not most of the seeds
    assert protocol_validity({"verdicts": ["holds", "fails"], "n": 2}, "holds")["valid"] is False
    assert protocol_validity("not run", "holds")["valid"] is None
    assert protocol_validity(w0, None)["valid"] is None


def test_the_design_reports_its_largest_rank_correlation():
    import pandas as pd
    from intent.study.family_claims import design_largest_rho

    d = pd.DataFrame({"coffee_stay_min": [1, 2, 3, 4], "coffee_turn_far": [4, 3, 2, 1],
                      "info_touch_delay": [1, 3, 2, 4], "sim_seed": [9, 8, 7, 6]})
    assert design_largest_rho(d) == 1.0                  # two columns in exact reverse order
    assert design_largest_rho(d[["coffee_stay_min", "info_touch_delay"]]) == 0.8
    assert design_largest_rho(d.iloc[:2]) is None


def test_seed_noise_counts_a_world_only_where_it_clears_world_0s_spread():
    """Claim 2b (smallest margin >= 0.05): world 0's seeds at 0.06 and 0.10 give a half range
    of 0.02; a world holds or fails only 0.02 past the threshold, else it is within seed noise;
    a verdict on the wrong side of the threshold is counted as a disagreement."""
    from intent.study import family_claims as fc

    def reading(cid, verdict, st, view="paper"):
        return {"id": cid, "view": view, "verdict": verdict, "statistic": st,
                "notebook": "02-feature-ablation", "claim": cid}

    worlds = [{"world": 0, "train_seed": s, "readings": [reading("2b", "fails", st),
                                                         reading("3", "fails", 0.5)]}
              for s, st in ((0, 0.06), (1, 0.10))]
    for w, (verdict, st) in enumerate([("holds", 0.09), ("holds", 0.06), ("fails", 0.02),
                                       ("fails", 0.04), ("fails", 0.08),
                                       ("not informative", 0.2)], start=1):
        worlds.append({"world": w, "train_seed": 0,
                       "readings": [reading("2b", verdict, st), reading("3", "fails", 0.4)]})
    out = fc.seed_noise({"worlds": worlds}, {"2b": {}, "3": {}, "8": {}})
    r = out["2b"]
    assert r["half_range"] == pytest.approx(0.02) and r["seeds"] == 2 and r["n"] == 6
    assert (r["holds"], r["within seed noise"], r["fails"], r["not informative"]) == (1, 2, 2, 1)
    assert r["disagreements"] == 1          # fails at 0.08, above the threshold
    assert "not one threshold" in out["3"]["why"]
    assert out["8"]["why"] == fc.NOT_IN_FAMILY["8"]
    assert fc.seed_noise_verdict("holds", 0.021, 0.02) == "holds"
    assert fc.seed_noise_verdict("holds", 0.019, 0.02) == "within seed noise"
    assert fc.seed_noise_verdict("not available", None, 0.02) == "not available"


def test_each_seed_noise_threshold_agrees_with_its_rules_text():
    """The thresholds are the rules' own: at the threshold the signed distance is 0, and it is
    positive on the side the claim's rule text names."""
    from intent.study import family_claims as fc
    from intent.study.claims import base

    assert fc.SEED_NOISE_RULES["2b"][1](base.MARGIN) == 0
    assert fc.SEED_NOISE_RULES["1"][1](0.5 + base.CHANCE_TOL) == pytest.approx(0)
    assert fc.SEED_NOISE_RULES["1"][1](0.5) > 0 > fc.SEED_NOISE_RULES["1"][1](0.6)
    assert fc.SEED_NOISE_RULES["7"][1](-0.3) > 0
    assert fc.SEED_NOISE_RULES["17"][1](3.5) > 0 > fc.SEED_NOISE_RULES["17"][1](2.5)


@pytest.mark.parametrize("median", [0.88, 0.899, 0.901, 0.95])
def test_claim_5s_seed_noise_threshold_is_where_its_rule_turns(median):
    """The threshold of SEED_NOISE_RULES is the claim rule's own: claim 5's rule, run on
    headlines whose median pooled AUROC is ``median``, holds exactly where the signed distance
    from the threshold is positive."""
    from intent.evaluate.controls import SAMPLE_CONTROLS
    from intent.study import paper
    from intent.study.claims.base import CONTROL, DISTANCE_SETS
    from intent.study.claims.sample import c_pooled
    from intent.study.family_claims import SEED_NOISE_RULES

    pooled = {m: {f: median for f in DISTANCE_SETS} for m in paper.PAPER_MODELS}
    pooled.update({name: {CONTROL: 0.5} for name in SAMPLE_CONTROLS})
    row = c_pooled({"02-feature-ablation": {"pooled_auroc": pooled}})
    assert row["measured"] == pytest.approx(median)
    margin = SEED_NOISE_RULES["5"][1](row["measured"])
    assert row["verdict"] == ("holds" if margin > 0 else "fails")


@pytest.mark.slow
def test_a_world_reads_anticipation_as_the_robot_meets_people():
    """A world measures its LSTM on f5 and f1 with the six anticipation controls on every
    person (coffee room, waiter, info robot), and the claims read those records: the
    notebooks' measurement, not the cut view."""
    from intent.evaluate.forecasts import ANTICIPATION_CONTROLS

    heads = family.world_headlines(worlds_with({}), sim_seed=0, train_seed=0,
                                   protocol=family.family_protocol(True), quick=True)
    for nb, places in (("04-sequence-level", {"coffee"}), ("06-robot-scenarios",
                                                           {"waiter", "info"})):
        recs = heads[nb]["anticipation"]
        assert {r["place"] for r in recs} == places
        assert {r["predictor"] for r in recs} == set(family.MEETING_PREDICTORS) | set(
            ANTICIPATION_CONTROLS)
        assert heads[nb]["anticipation_view"]["metric"] == "auroc_matched"
    got = {r["id"]: r for r in family.claim_readings(heads) if r["view"] == "paper"}
    for cid in ("19a", "19b", "19c"):
        # the records are there: a verdict, or no verdict for too few interacting people
        assert "needs the anticipation records" not in got[cid]["why"], got[cid]
        assert got[cid]["verdict"] != "not available" or "interacting people" in got[cid]["why"]


def test_a_cold_run_counts_its_cached_fits_at_their_recorded_cost():
    recs = [{"cached": True, "cpu_seconds": 40.0}, {"cached": False, "cpu_seconds": 25.0},
            {"cached": True, "cpu_seconds": None}]
    # 30 CPU s here (the 25 s fit that ran among them) and 40 s of fits read back
    assert family.cold_cpu_seconds(30.0, recs) == 70.0
    worlds = [{"cpu_seconds_cold": 1000.0}, {"cpu_seconds_cold": 1500.0}]
    cost = family.family_cost(worlds, budget_cpu_s=3000.0)
    assert cost == {"runs": 2, "cpu_seconds_cold": 2500.0, "cpu_seconds_per_run": 1250.0,
                    "budget_cpu_seconds": 3000.0, "within_budget": True}
    assert family.family_cost(worlds, budget_cpu_s=2000.0)["within_budget"] is False
    assert family.family_cost([{"cpu_seconds_cold": None}])["within_budget"] is None


def test_the_cost_table_says_what_the_family_costs_and_what_this_run_spent():
    worlds = [{"cpu_seconds_cold": 200.0, "cpu_seconds": 20.0},
              {"cpu_seconds_cold": 180.0, "cpu_seconds": 180.0}]
    tab = family.family_cost_table({"worlds": worlds})
    assert tab.loc["CPU seconds from an empty cache", "family"] == 380.0
    assert tab.loc["CPU seconds in this run (the workers')", "family"] == 200.0
    assert tab.loc["within the budget", "family"] == "yes"
