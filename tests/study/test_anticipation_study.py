"""The anticipation view as the notebooks compute it: every configuration of report 04 gets its
lead-time records, the presence controls are marked zero by construction, the refused
learnt-sign time control is not drawn, and the table and figure render."""
from __future__ import annotations

import pytest

from intent import evaluate as ev
from intent import study
from intent.study import plots

from evaluate.synthetic import labelled_data


@pytest.fixture(scope="module")
def seq():
    data = labelled_data(n_seq=60, seed=2, kind="approach")
    f1 = ev.cross_val_predict_sequences("lc", data, "f1", n_folds=3, seed=0, cache=False)
    return study.sequence_study(data, "lc", "f5", n_folds=3, seed=0, n_boot=0, label="lc_f5",
                                extra={"lc_f1": f1})[2]


def test_every_configuration_has_a_lead_time_curve(seq):
    configs = {r["config"] for r in seq["lead_time"]}
    assert configs == {"lc_f5", "lc_f1", *ev.SEQUENCE_CONTROLS}
    assert "time_since_start" not in configs                  # refused at sequence level
    leads = sorted({r["lead_s"] for r in seq["lead_time"]})
    assert leads == list(ev.LEAD_TIMES_S)
    for r in seq["lead_time"]:
        assert set(r) >= {"config", "lead_s", "auroc", "recall", "n_positive",
                          "n_positive_left_out", "enough", "zero_by_construction"}
        assert r["zero_by_construction"] == (r["config"] in study.PRESENCE_CONTROLS)
        if r["zero_by_construction"] and r["auroc"] is not None:
            assert r["auroc"] == 0.5 and r["recall"] in (0.0, None)
    # fewer positives the earlier the decision must come
    n = {r["lead_s"]: r["n_positive"] for r in seq["lead_time"] if r["config"] == "lc_f5"}
    assert all(n[a] >= n[b] for a, b in zip(sorted(n), sorted(n)[1:]))
    assert seq["anticipation"]["lc_f5"]["lead_s"] == 0.0 and "arrival" in seq["anticipation_rule"]
    assert seq["extra"]["lc_f1"]["operating"]["threshold"] == \
        [r for r in seq["lead_time"] if r["config"] == "lc_f1"][0]["threshold"]


def test_the_table_and_the_figure_render(seq):
    tab = study.anticipation_table(seq)
    assert {"lc f5", "lc f1", "dwell so far", "elapsed"} <= set(tab.index)
    assert "0 s before arrival: sequence AUROC" in tab.columns
    assert "zero by construction" in tab.loc["dwell so far", "0 s before arrival: positives (left out)"]
    fig = plots.lead_time(seq["lead_time"], title="t")
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "lc f5" in labels and "dwell so far" not in labels
    assert "dwell so far" in fig.legends[0].get_title().get_text()
