"""The fit grid on a Dask cluster (DASK_SCHEDULER) gives the local numbers bit for bit."""
from __future__ import annotations

import numpy as np
import pytest

from intent import evaluate as ev
from intent.simulate import simulate
from intent.dataset import label_simulation
from intent.evaluate.runner import dask_client
from intent.models import make_model

distributed = pytest.importorskip("distributed")

# small but real: fits of the default LSTM (converged recipe) and MLP, 3 folds
LSTM_SMALL = dict(hidden_size=6, max_epochs=8, patience=2)


@pytest.fixture(scope="module")
def data():
    return label_simulation(simulate("coffee", seed=0, n_sequences=80))


@pytest.fixture(scope="module")
def cluster():
    import torch
    # the in-process workers are threads of this process: one torch thread everywhere, as
    # in a local run's worker processes
    old = torch.get_num_threads()
    torch.set_num_threads(1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as c:
        yield c
    torch.set_num_threads(old)


def _oof(data, model, n_jobs=2):
    return ev.cross_val_predict_sequences(model, data, "f5", n_folds=3, seed=0,
                                          n_jobs=n_jobs, cache=False)


@pytest.mark.slow
def test_dask_cluster_gives_the_local_out_of_fold_predictions(data, cluster, monkeypatch):
    lstm = make_model("lstm", seed=0, **LSTM_SMALL)
    mlp = make_model("mlp", seed=0, max_train_samples=1500)
    monkeypatch.delenv(ev.ENV_DASK_SCHEDULER, raising=False)
    assert ev.dask_scheduler() is None
    local = {name: _oof(data, m) for name, m in (("lstm", lstm), ("mlp", mlp))}
    monkeypatch.setenv(ev.ENV_DASK_SCHEDULER, cluster.scheduler_address)
    assert ev.dask_scheduler() == cluster.scheduler_address
    client = dask_client(cluster.scheduler_address)
    with distributed.get_task_stream(client=client) as stream:
        remote = {name: _oof(data, m) for name, m in (("lstm", lstm), ("mlp", mlp))}
    assert len(stream.data) >= 6, "the 2 x 3 fits did not run on the cluster"
    for name in local:
        a, b = local[name]["proba"].to_numpy(), remote[name]["proba"].to_numpy()
        assert np.all(np.isfinite(a))
        assert np.array_equal(a, b), f"{name}: dask and local predictions differ"
        assert [i["history"] for i in local[name].attrs["infos"]] == \
            [i["history"] for i in remote[name].attrs["infos"]]
    # a real model, not a constant: the out-of-fold AUROC is well above chance
    assert ev.pooled_auroc(local["lstm"]) > 0.7


@pytest.mark.slow
def test_unreachable_scheduler_is_a_clear_error(data, monkeypatch):
    monkeypatch.setenv(ev.ENV_DASK_SCHEDULER, "127.0.0.1:9")
    monkeypatch.setenv("DASK_CONNECT_TIMEOUT_S", "1.5")
    lc = make_model("lc", seed=0)
    with pytest.raises(RuntimeError, match=r"DASK_SCHEDULER within 1.5 s"):
        _oof(data, lc)


def test_the_connect_timeout_is_read_and_checked(monkeypatch):
    from intent.evaluate import runner

    monkeypatch.delenv(runner.ENV_DASK_CONNECT_TIMEOUT, raising=False)
    assert runner.dask_connect_timeout_s() == runner.DASK_CONNECT_TIMEOUT_S
    monkeypatch.setenv(runner.ENV_DASK_CONNECT_TIMEOUT, "2.5")
    assert runner.dask_connect_timeout_s() == 2.5
    for bad in ("soon", "0", "-3"):
        monkeypatch.setenv(runner.ENV_DASK_CONNECT_TIMEOUT, bad)
        with pytest.raises(ValueError, match="DASK_CONNECT_TIMEOUT_S=.*positive number"):
            runner.dask_connect_timeout_s()
