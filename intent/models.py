"""The paper's four classifiers and a training-free engagement baseline (paper, sec. 3.3).

All models follow the scikit-learn estimator conventions and one call signature::

    model = make_model("lstm", seed=0)
    model.fit(X, y, groups=sequence_id)          # X: (n_samples, k) features, y: 0/1
    p = model.predict_proba(X, groups=sequence_id)[:, 1]

``groups`` (the sequence id of every row; rows of one sequence contiguous and time ordered) is
required by the sequence model (``lstm``) and ignored by the static ones. Feature scaling is
fitted on the training rows only, inside the estimator.

* ``lc``  -- logistic regression (standardised inputs).
* ``rf``  -- random forest.
* ``mlp`` -- multi-layer perceptron, 2 hidden layers of 30 logistic (sigmoid) units.
* ``lstm`` -- :class:`LSTMClassifier`, PyTorch: 2 stacked LSTM layers with a 10-d hidden
  state, a linear read-out and a sigmoid at every time step (causal: the probability at a
  sample depends on that sample and the earlier ones of its sequence only).
* ``engagement`` -- :class:`EngagementScore`, the Webb-Lemaignan "visual social engagement"
  score as computed by ROS4HRI ``hri_engagement``; it needs no training.
"""
from __future__ import annotations

import copy
import math
import warnings
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.ensemble import RandomForestClassifier
from sklearn.exceptions import ConvergenceWarning
from sklearn.linear_model import LogisticRegression
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.validation import check_is_fitted

__all__ = [
    "MODEL_NAMES", "make_model", "StaticClassifier", "LSTMClassifier", "EngagementScore",
    "RandomScore", "engagement_score", "sequence_slices", "n_parameters", "loss_window",
    "fit_history", "ValLossMLP", "fit_cached",
]

#: Valid names for :func:`make_model`.
MODEL_NAMES = ("lc", "rf", "mlp", "lstm", "engagement", "random")


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------

def _check_Xy(X, y=None):
    X = np.asarray(X, dtype=np.float64)
    if X.ndim == 1:
        X = X[:, None]
    if X.ndim != 2:
        raise ValueError(f"X must be 2-D (n_samples, n_features); got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("X contains NaN or infinite values; drop or impute them before fitting")
    if y is None:
        return X
    y = np.asarray(y).ravel()
    if len(y) != len(X):
        raise ValueError(f"X has {len(X)} rows but y has {len(y)}")
    return X, y


def _binary_classes(y) -> np.ndarray:
    classes = np.unique(y)
    if len(classes) != 2 or not set(classes.tolist()) <= {0, 1}:
        raise ValueError(f"y must hold both classes 0 and 1 (interacts); got classes {classes}")
    return classes


def sequence_slices(groups) -> list[slice]:
    """Contiguous row ranges of each sequence, in row order.

    Parameters
    ----------
    groups : sequence id of every row; the rows of one sequence must be contiguous (and, for a
        sequence model, time ordered), as in ``LabelledData.samples``.

    Raises ``ValueError`` when a sequence id appears in two separate runs of rows.
    """
    g = np.asarray(groups).ravel()
    if len(g) == 0:
        return []
    starts = np.r_[0, np.flatnonzero(g[1:] != g[:-1]) + 1]
    ends = np.r_[starts[1:], len(g)]
    if len(np.unique(g[starts])) != len(starts):
        raise ValueError("the rows of each sequence must be contiguous (sort samples by "
                         "sequence_id, t); some sequence id appears in two separate runs")
    return [slice(int(a), int(b)) for a, b in zip(starts, ends)]


def n_parameters(module) -> int:
    """Number of trainable parameters of a torch module."""
    return int(sum(p.numel() for p in module.parameters() if p.requires_grad))


# --------------------------------------------------------------------------------------------
# static models (lc, rf, mlp)
# --------------------------------------------------------------------------------------------

class StaticClassifier(ClassifierMixin, BaseEstimator):
    """A per-sample scikit-learn classifier behind a ``StandardScaler``.

    Parameters
    ----------
    estimator : an unfitted scikit-learn classifier; cloned at fit.
    scale : standardise the features (fitted on the training rows) before the estimator.
    max_train_samples : fit on at most this many training rows, drawn at random (seeded by
        ``seed``) without replacement; None uses all rows. Prediction always covers all rows.
    seed : seed of that subsample.

    ``fit``/``predict_proba`` accept and ignore ``groups``, so that static and sequence models
    are called the same way. After fit, ``pipeline_`` is the fitted ``Pipeline``.
    """

    is_sequence_model = False

    def __init__(self, estimator=None, scale: bool = True, max_train_samples: int | None = None,
                 seed: int = 0):
        self.estimator = estimator
        self.scale = scale
        self.max_train_samples = max_train_samples
        self.seed = seed

    def fit(self, X, y, groups=None, sample_weight=None):
        """Fit on the rows of ``X, y``; rows whose ``sample_weight`` is 0 (the history of a
        sequence, out of the loss) are dropped first, before the ``max_train_samples``
        subsample, and the number dropped is kept in ``n_dropped_weight0_``. Other weights
        are not used (the per-sample models fit every kept row alike)."""
        X, y = _check_Xy(X, y)
        w = _check_weights(sample_weight, len(X))
        self.n_dropped_weight0_ = 0
        if w is not None:
            self.n_dropped_weight0_ = int(np.sum(w == 0))
            X, y = X[w > 0], y[w > 0]
        self.classes_ = _binary_classes(y)
        self.n_train_rows_ = len(X)
        if self.max_train_samples and len(X) > self.max_train_samples:
            # consecutive 10 Hz samples of one person are near duplicates for a per-sample
            # model: a seeded random subset of the training rows carries the same information
            rows = np.sort(np.random.default_rng(self.seed).choice(
                len(X), int(self.max_train_samples), replace=False))
            X, y = X[rows], y[rows]
            if len(np.unique(y)) < 2:
                raise ValueError("the training subsample holds one class; raise "
                                 "max_train_samples")
        steps = [("scaler", StandardScaler())] if self.scale else []
        est = clone(self.estimator) if self.estimator is not None else LogisticRegression()
        bs = est.get_params().get("batch_size")
        if isinstance(bs, int) and bs > len(X):
            est.set_params(batch_size=len(X))      # small data: one batch
        with warnings.catch_warnings():
            # an epoch cap that is reached is recorded (fit_history: hit_cap), not warned
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.pipeline_ = Pipeline(steps + [("clf", est)]).fit(X, y.astype(int))
        self.n_features_in_ = X.shape[1]
        clf = self.pipeline_.named_steps["clf"]
        if hasattr(clf, "history_"):
            for a in ("history_", "best_epoch_", "stopped_epoch_", "epoch_limit_", "hit_cap_"):
                setattr(self, a, getattr(clf, a))
        return self

    def predict_proba(self, X, groups=None) -> np.ndarray:
        check_is_fitted(self, "pipeline_")
        X = _check_Xy(X)
        return self.pipeline_.predict_proba(X)

    def predict(self, X, groups=None) -> np.ndarray:
        return self.classes_[(self.predict_proba(X, groups)[:, 1] > 0.5).astype(int)]


def _lc(seed: int, **params) -> StaticClassifier:
    outer, params = _split_params(params)
    kw = dict(max_iter=1000)
    kw.update(params)
    return StaticClassifier(LogisticRegression(random_state=seed, **kw), seed=seed, **outer)


#: Training rows of the RF and MLP (a seeded random subset of the training samples; the
#: coffee data hold ~5 x 10^5 training samples per fold at 10 Hz, ~1 in 13 is kept).
STATIC_MAX_TRAIN_SAMPLES = 40_000


def _split_params(params):
    outer = {k: params.pop(k) for k in ("max_train_samples", "scale") if k in params}
    return outer, params


def _rf(seed: int, **params) -> StaticClassifier:
    # The paper states no RF hyper-parameters. Chosen for speed on ~10^5 correlated samples:
    # 50 trees, each on a 25% bootstrap of the training subsample, leaves of >= 20 samples.
    outer, params = _split_params(params)
    kw = dict(n_estimators=50, max_samples=0.25, min_samples_leaf=20, n_jobs=1)
    kw.update(params)
    return StaticClassifier(RandomForestClassifier(random_state=seed, **kw), seed=seed,
                            **{"max_train_samples": STATIC_MAX_TRAIN_SAMPLES, **outer})


class ValLossMLP(MLPClassifier):
    """scikit-learn's ``MLPClassifier`` (Adam), early-stopped on the validation *loss*.

    sklearn's own ``early_stopping`` watches the validation accuracy; here, with
    ``early_stopping=True``, a seeded ``validation_fraction`` of the rows is held out, one
    epoch is run at a time (``partial_fit`` on the other rows, reshuffled every epoch), and
    training stops when the held-out log-loss has not improved by more than ``tol`` for
    ``n_iter_no_change`` epochs; the best epoch's weights are kept. ``max_iter`` is the
    epoch bound. With ``early_stopping=False`` it is plain ``MLPClassifier``.

    After fit: ``history_`` (per epoch ``epoch, train_loss, val_loss``), ``best_epoch_``,
    ``stopped_epoch_``, ``epoch_limit_`` (= ``max_iter``) and ``hit_cap_``.
    """

    def fit(self, X, y, sample_weight=None):
        if not self.early_stopping:
            return super().fit(X, y, sample_weight=sample_weight)
        from sklearn.metrics import log_loss
        X = np.asarray(X, dtype=np.float64)
        y = np.asarray(y)
        classes = np.unique(y)
        rng = np.random.default_rng(self.random_state)
        n_val = int(round(self.validation_fraction * len(X)))
        perm = rng.permutation(len(X))
        va, tr = perm[:n_val], perm[n_val:]
        if n_val < 2 or len(np.unique(y[tr])) < 2 or len(np.unique(y[va])) < 2:
            raise ValueError(f"{len(X)} rows are too few to hold out a validation split "
                             "with both classes; use early_stopping=False")
        best, bad, best_state = math.inf, 0, None
        self.history_, self.best_epoch_, self.hit_cap_ = [], 0, True
        self.early_stopping = False     # partial_fit refuses sklearn's own early stopping
        try:
            for epoch in range(1, int(self.max_iter) + 1):
                rows = tr[rng.permutation(len(tr))]
                self.partial_fit(X[rows], y[rows], classes=classes)
                va_loss = float(log_loss(y[va], self.predict_proba(X[va]), labels=classes))
                self.history_.append(dict(epoch=epoch, train_loss=float(self.loss_),
                                          val_loss=va_loss))
                if va_loss < best - self.tol:
                    best, bad, self.best_epoch_ = va_loss, 0, epoch
                    best_state = ([c.copy() for c in self.coefs_],
                                  [b.copy() for b in self.intercepts_])
                else:
                    bad += 1
                    if bad >= self.n_iter_no_change:
                        self.hit_cap_ = False
                        break
        finally:
            self.early_stopping = True
        self.coefs_, self.intercepts_ = best_state
        self.stopped_epoch_ = len(self.history_)
        self.epoch_limit_ = int(self.max_iter)
        return self


def _mlp(seed: int, **params) -> StaticClassifier:
    # Paper: 2 hidden layers of 30 sigmoid units (~1.2k parameters). Adam on mini-batches of
    # 250 samples until the log-loss on a 10% validation split of the training rows stops
    # improving (5 epochs without a gain > 1e-4; the epoch bound of 300 is a safety net).
    outer, params = _split_params(params)
    kw = dict(hidden_layer_sizes=(30, 30), activation="logistic", batch_size=250,
              learning_rate_init=1e-2, max_iter=300, early_stopping=True,
              validation_fraction=0.1, n_iter_no_change=5, tol=1e-4)
    kw.update(params)
    return StaticClassifier(ValLossMLP(random_state=seed, **kw), seed=seed,
                            **{"max_train_samples": STATIC_MAX_TRAIN_SAMPLES, **outer})


def fit_history(model) -> dict:
    """Training record of a fitted model, for the fit info of :mod:`intent.evaluate`:
    ``history`` (list of ``{epoch, train_loss, val_loss}``), ``epochs`` (run),
    ``best_epoch``, ``stopped_epoch``, ``epoch_limit`` and ``hit_cap`` (the fit ended at its
    epoch bound, not by early stopping). Models trained without epochs (lc, rf, engagement)
    give ``epochs=0``, an empty history and ``hit_cap=None``."""
    hist = list(getattr(model, "history_", []) or [])
    if not hist:
        return dict(history=[], epochs=0, best_epoch=None, stopped_epoch=None,
                    epoch_limit=None, hit_cap=None)
    return dict(history=[dict(epoch=int(h["epoch"]), train_loss=float(h["train_loss"]),
                              val_loss=float(h["val_loss"])) for h in hist],
                epochs=len(hist), best_epoch=int(model.best_epoch_),
                stopped_epoch=int(model.stopped_epoch_), epoch_limit=int(model.epoch_limit_),
                hit_cap=bool(model.hit_cap_))


# --------------------------------------------------------------------------------------------
# LSTM
# --------------------------------------------------------------------------------------------

def _torch():
    import torch  # local import: importing intent must not pay for torch
    return torch


def _make_net(input_size: int, hidden_size: int, num_layers: int):
    torch = _torch()
    nn = torch.nn

    class LSTMNet(nn.Module):
        """Stacked LSTM and a linear read-out at every step: logits of shape (B, L)."""

        def __init__(self):
            super().__init__()
            self.lstm = nn.LSTM(input_size=input_size, hidden_size=hidden_size,
                                num_layers=num_layers, batch_first=True)
            self.head = nn.Linear(hidden_size, 1)

        def forward(self, x):
            out, _ = self.lstm(x)
            return self.head(out).squeeze(-1)

    return LSTMNet()


def _seeded_init(module, seed: int) -> None:
    """Initialise every parameter as torch's defaults for ``nn.LSTM`` and ``nn.Linear`` do
    (uniform in +-1/sqrt(hidden size), resp. +-1/sqrt(fan in)), from a private generator
    seeded with ``seed``: no global RNG state, so fits running in threads of one process (a
    Dask worker) cannot disturb each other's initial weights."""
    torch = _torch()
    g = torch.Generator().manual_seed(int(seed))
    with torch.no_grad():
        for name, p in module.named_parameters():
            if name.startswith("lstm."):
                bound = 1.0 / math.sqrt(module.lstm.hidden_size)
            else:
                bound = 1.0 / math.sqrt(module.head.in_features)
            torch.nn.init.uniform_(p, -bound, bound, generator=g)


def _pad_batches(seqs_X, seqs_y, order, batch_size: int, seqs_w=None):
    """Group sequences (indices ``order``, sorted by length) into zero-padded batches.

    Returns a list of (x (B, L, k) float32, y (B, L) float32, w (B, L) float32, idx) tensors;
    ``w`` is the loss weight of every step: ``seqs_w`` (1 where None) at real steps, 0 at the
    padding. Padding goes after the end of each sequence; the network is causal, so padding
    never changes the outputs at real steps, and its zero weight keeps it out of the loss.
    """
    torch = _torch()
    batches = []
    for b0 in range(0, len(order), batch_size):
        idx = order[b0:b0 + batch_size]
        lens = [len(seqs_X[i]) for i in idx]
        L = max(lens)
        k = seqs_X[idx[0]].shape[1]
        xb = np.zeros((len(idx), L, k), dtype=np.float32)
        yb = np.zeros((len(idx), L), dtype=np.float32)
        wb = np.zeros((len(idx), L), dtype=np.float32)
        for j, i in enumerate(idx):
            n = lens[j]
            xb[j, :n] = seqs_X[i]
            if seqs_y is not None:
                yb[j, :n] = seqs_y[i]
            wb[j, :n] = 1.0 if seqs_w is None else seqs_w[i]
        batches.append((torch.from_numpy(xb), torch.from_numpy(yb), torch.from_numpy(wb),
                        np.asarray(idx)))
    return batches


def _check_weights(sample_weight, n: int) -> np.ndarray | None:
    """Per-row loss weights (>= 0, finite, one per row) as float64, or None."""
    if sample_weight is None:
        return None
    w = np.asarray(sample_weight, dtype=np.float64).ravel()
    if len(w) != n:
        raise ValueError(f"X has {n} rows but sample_weight has {len(w)}")
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        bad = int(np.flatnonzero(~np.isfinite(w) | (w < 0))[0])
        raise ValueError(f"sample_weight must be finite and >= 0; row {bad} holds {w[bad]}")
    if not np.any(w > 0):
        raise ValueError("every sample_weight is 0: nothing to train on")
    return w


def loss_window(w: np.ndarray | None, n: int, max_steps: int | None) -> slice:
    """Steps of one sequence (``n`` steps, loss weights ``w``) kept for training.

    Steps after the last weighted step are dropped (the network is causal: they change
    nothing before them). If more than ``max_steps`` remain, the window of ``max_steps``
    steps is kept that starts at the first weighted step ``a`` minus as much history as fits:
    start ``max(0, a - (max_steps - span))`` where ``span`` is the weighted span's length
    (first to last weighted step). All-ones weights give the first ``max_steps`` steps; a long
    positive sequence whose loss covers its last 10 s keeps those 10 s and the history before
    them up to ``max_steps`` in all. A window that starts after step 0 starts from a zero
    state (the history before it is not fed).
    """
    if w is None:
        a, e = 0, n
    else:
        nz = np.flatnonzero(w > 0)
        if len(nz) == 0:
            return slice(0, 0)
        a, e = int(nz[0]), int(nz[-1]) + 1
    if not max_steps or e <= int(max_steps):
        return slice(0, e)
    T = int(max_steps)
    s0 = max(0, a - max(0, T - (e - a)))
    return slice(s0, min(e, s0 + T))


class _Threads:
    """Context manager: run torch with ``n`` intra-op threads, then restore."""

    def __init__(self, n: int | None):
        self.n = n

    def __enter__(self):
        torch = _torch()
        self.old = torch.get_num_threads()
        if self.n:
            torch.set_num_threads(int(self.n))
        return self

    def __exit__(self, *exc):
        _torch().set_num_threads(self.old)
        return False


class LSTMClassifier(ClassifierMixin, BaseEstimator):
    """Causal LSTM classifier over whole sequences (paper: 2 LSTM cells, 10-d hidden state).

    Trained with binary cross-entropy on every weighted time step of zero-padded,
    length-bucketed batches of sequences (Adam, exponentially decaying learning rate), until
    the loss on a held-out fraction of the training sequences stops improving (early
    stopping; the best epoch's weights are kept). ``max_epochs`` is a safety bound, not the
    budget: with the defaults, fits stop on their validation loss. Seeded and CPU-only.

    The default recipe: batches of 32 sequences, Adam from lr 3e-2 decayed by 0.8 every
    epoch, stop after 6 epochs without a validation-loss gain > 1e-4, at most 100 epochs
    (coffee folds stop after 18-23 epochs, best at 12-17; three times the patience and the
    bound give the same best epochs, hence the same model).

    Parameters
    ----------
    hidden_size, num_layers : LSTM size (paper: 10 and 2; ~1.6k parameters with 6 inputs).
    lr : Adam learning rate of the first epoch.
    lr_decay : the learning rate is multiplied by this after every epoch (exponential decay;
        by ``lr_decay ** (1 / stretch)`` on small training sets, see ``min_updates``).
    batch_size : sequences per mini-batch.
    max_epochs : upper bound on passes over the training sequences (a fit that reaches it
        records ``hit_cap_ = True``); times ``stretch`` on small training sets.
    min_updates : batches an epoch of the schedule holds at least. A training set of fewer
        batches per epoch (an early SSL day) has its decay, patience and epoch bound
        stretched by ``stretch = min_updates / batches per epoch`` (``schedule_stretch_``), so
        it gets as many updates at each learning rate as a set of ``min_updates`` batches
        (0: no stretch).
    patience : stop after this many epochs without a validation-loss improvement
        (> ``min_delta``; times ``stretch``); the best epoch's weights are kept.
    val_fraction : fraction of training sequences held out for early stopping (none when
        fewer than 10 sequences; then all epochs up to the limit run).
    weight_decay : Adam L2 penalty.
    grad_clip : gradient-norm clip.
    max_train_steps : train on at most this many steps of each training sequence (200 =
        20 s at 10 Hz; None = whole sequences), chosen by :func:`loss_window` so that the
        weighted (loss) steps are kept: with all-ones weights the first ``max_train_steps``
        steps; for a sequence whose loss covers only its end, that end and the history before
        it. Prediction always covers whole sequences from a zero state.
    length_jitter : width of the uniform jitter added to log(length) when batches are drawn
        each epoch (0.3: sequences within a factor ~1.35 of length share batches).
    seed : seeds the validation split, the initial weights and the batch order.
    n_threads : torch intra-op threads during fit/predict (1 is fastest for this small net).

    ``fit(X, y, groups, sample_weight=None)``: ``sample_weight`` (one per row, >= 0) weighs
    each step's loss (training and validation); weight-0 rows are fed through the network as
    history but contribute nothing to the loss. None means all ones.

    Attributes after fit
    --------------------
    scaler_ : fitted ``StandardScaler`` on the input features (all rows, weighted or not).
    module_ : torch module with ``lstm`` (``torch.nn.LSTM``, batch_first) and ``head``
        (``torch.nn.Linear(hidden_size, 1)``); probability at step i is
        ``sigmoid(head(lstm(scaled x[:i+1]))[-1])``.
    history_ : list of dicts per epoch: ``epoch, train_loss, val_loss, lr, seconds``.
    best_epoch_ : epoch whose weights were kept.
    stopped_epoch_ : last epoch run; ``epoch_limit_`` : the bound; ``hit_cap_`` : True when
        the fit ended at the bound rather than by early stopping.
    n_train_samples_ : weighted samples (time steps) the loss was computed on per epoch;
        ``n_input_steps_`` : steps fed per epoch (weighted + history).
    fit_seconds_ : wall time of fit, seconds.
    """

    is_sequence_model = True

    def __init__(self, hidden_size: int = 10, num_layers: int = 2, lr: float = 3e-2,
                 batch_size: int = 32, max_epochs: int = 100, min_updates: int = 20,
                 patience: int = 6, lr_decay: float = 0.8,
                 val_fraction: float = 0.15, weight_decay: float = 0.0, grad_clip: float = 1.0,
                 min_delta: float = 1e-4, max_train_steps: int | None = 200,
                 length_jitter: float = 0.3, seed: int = 0, n_threads: int | None = 1):
        self.hidden_size = hidden_size
        self.num_layers = num_layers
        self.lr = lr
        self.batch_size = batch_size
        self.max_epochs = max_epochs
        self.min_updates = min_updates
        self.lr_decay = lr_decay
        self.patience = patience
        self.val_fraction = val_fraction
        self.weight_decay = weight_decay
        self.grad_clip = grad_clip
        self.min_delta = min_delta
        self.max_train_steps = max_train_steps
        self.length_jitter = length_jitter
        self.seed = seed
        self.n_threads = n_threads

    # -- helpers -----------------------------------------------------------------------------
    @staticmethod
    def _split(X, groups, y=None):
        if groups is None:
            raise ValueError("LSTMClassifier is a sequence model: pass groups=sequence_id of "
                             "every row (rows of a sequence contiguous and time ordered)")
        groups = np.asarray(groups).ravel()
        if len(groups) != len(X):
            raise ValueError(f"X has {len(X)} rows but groups has {len(groups)}")
        sl = sequence_slices(groups)
        xs = [X[s] for s in sl]
        ys = None if y is None else [y[s] for s in sl]
        return sl, xs, ys

    def _loss(self, batches, train: bool, opt=None, order=None):
        """Weighted mean BCE over the batches (one pass; an update per batch if ``train``)."""
        torch = _torch()
        bce = torch.nn.functional.binary_cross_entropy_with_logits
        total, count = 0.0, 0.0
        seq = order if order is not None else range(len(batches))
        for bi in seq:
            xb, yb, wb, _ = batches[bi]
            wsum = float(wb.sum())
            if wsum <= 0:
                continue
            if train:
                opt.zero_grad()
                loss = bce(self.module_(xb), yb, weight=wb, reduction="sum") / wsum
                loss.backward()
                if self.grad_clip:
                    torch.nn.utils.clip_grad_norm_(self.module_.parameters(), self.grad_clip)
                opt.step()
            else:
                with torch.no_grad():
                    loss = bce(self.module_(xb), yb, weight=wb, reduction="sum") / wsum
            total += float(loss.detach()) * wsum
            count += wsum
        return total / count if count else float("nan")

    # -- API ---------------------------------------------------------------------------------
    def fit(self, X, y, groups=None, sample_weight=None):
        import time
        torch = _torch()
        t0 = time.perf_counter()
        X, y = _check_Xy(X, y)
        w = _check_weights(sample_weight, len(X))
        self.classes_ = _binary_classes(y if w is None else y[w > 0])
        self.n_features_in_ = X.shape[1]
        self.scaler_ = StandardScaler().fit(X if w is None else X[w > 0])
        Xs = self.scaler_.transform(X).astype(np.float32)
        sl, xs, ys = self._split(Xs, groups, y.astype(np.float32))
        ws = None if w is None else [w[s].astype(np.float32) for s in sl]
        # the steps of each sequence that are trained on (loss_window: weighted steps kept)
        win = [loss_window(None if ws is None else ws[i], len(xs[i]), self.max_train_steps)
               for i in range(len(xs))]
        keep = [i for i, s in enumerate(win) if s.stop > s.start]
        xs = [xs[i][win[i]] for i in keep]
        ys = [ys[i][win[i]] for i in keep]
        ws = None if ws is None else [ws[i][win[i]] for i in keep]
        rng = np.random.default_rng(self.seed)
        n_seq = len(xs)
        perm = rng.permutation(n_seq)
        n_val = int(round(self.val_fraction * n_seq)) if n_seq >= 10 else 0
        val_idx, tr_idx = perm[:n_val], perm[n_val:]
        lengths = np.array([len(a) for a in xs])
        wsum = np.array([len(a) if ws is None else float(ws[i].sum())
                         for i, a in enumerate(xs)])
        loglen = np.log(np.maximum(lengths, 1))

        def buckets():
            # length-bucketed batches, re-drawn every epoch: sequences sorted by log length
            # plus seeded jitter, so batches change between epochs while padding stays small
            key = loglen[tr_idx] + rng.uniform(0.0, self.length_jitter, len(tr_idx))
            return _pad_batches(xs, ys, tr_idx[np.argsort(key, kind="stable")],
                                self.batch_size, ws)

        va_sorted = val_idx[np.argsort(lengths[val_idx], kind="stable")]
        with _Threads(self.n_threads):
            self.module_ = _make_net(self.n_features_in_, self.hidden_size, self.num_layers)
            _seeded_init(self.module_, self.seed)
            va_b = _pad_batches(xs, ys, va_sorted, 4 * self.batch_size, ws) if n_val else []
            opt = torch.optim.Adam(self.module_.parameters(), lr=self.lr,
                                   weight_decay=self.weight_decay)
            n_batches = max(1, math.ceil(len(tr_idx) / self.batch_size))
            # small data: an epoch of fewer than min_updates batches counts as a fraction
            # 1/stretch of one; the decay per epoch, the patience and the epoch bound are
            # stretched alike, so a small training set gets as many updates at each learning
            # rate as one of min_updates batches per epoch
            stretch = max(1.0, int(self.min_updates or 0) / n_batches)
            epoch_limit = int(math.ceil(int(self.max_epochs) * stretch))
            self.epoch_limit_ = epoch_limit
            gamma = float(self.lr_decay or 1.0) ** (1.0 / stretch)
            sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=gamma)
            patience = int(math.ceil(int(self.patience) * stretch))
            self.schedule_stretch_ = float(stretch)
            best, best_state, bad = math.inf, None, 0
            self.history_ = []
            self.best_epoch_ = 0
            self.hit_cap_ = True
            for epoch in range(1, epoch_limit + 1):
                te = time.perf_counter()
                lr_now = float(opt.param_groups[0]["lr"])
                self.module_.train()
                tr_b = buckets()
                order = rng.permutation(len(tr_b))
                tr_loss = self._loss(tr_b, True, opt, order)
                self.module_.eval()
                va_loss = self._loss(va_b, False) if va_b else tr_loss
                sched.step()
                self.history_.append(dict(epoch=epoch, train_loss=tr_loss, val_loss=va_loss,
                                          lr=lr_now, seconds=time.perf_counter() - te))
                if getattr(self, "epoch_callback", None) is not None:  # progress (CLI)
                    self.epoch_callback(epoch, epoch_limit, tr_loss, va_loss)
                if va_loss < best - self.min_delta:
                    best, bad, self.best_epoch_ = va_loss, 0, epoch
                    best_state = copy.deepcopy(self.module_.state_dict())
                else:
                    bad += 1
                    if va_b and bad >= patience:
                        self.hit_cap_ = False
                        break
            if best_state is not None:
                self.module_.load_state_dict(best_state)
            self.module_.eval()
        self.stopped_epoch_ = len(self.history_)
        self.n_train_samples_ = int(round(sum(wsum[tr_idx])))
        self.n_input_steps_ = int(sum(lengths[tr_idx]))
        self.n_val_sequences_ = int(n_val)
        self.fit_seconds_ = time.perf_counter() - t0
        return self

    def predict_proba(self, X, groups=None) -> np.ndarray:
        """Per-sample probabilities (n, 2); column 1 is P(interacts) at each step, computed by
        running the network over each whole sequence from a zero state."""
        torch = _torch()
        check_is_fitted(self, "module_")
        X = _check_Xy(X)
        if X.shape[1] != self.n_features_in_:
            raise ValueError(f"X has {X.shape[1]} features; the model was fitted on "
                             f"{self.n_features_in_}")
        Xs = self.scaler_.transform(X).astype(np.float32)
        sl, xs, _ = self._split(Xs, groups)
        lengths = np.array([len(a) for a in xs])
        order = np.argsort(lengths, kind="stable")
        p = np.empty(len(X), dtype=np.float64)
        with _Threads(self.n_threads), torch.no_grad():
            self.module_.eval()
            for xb, _, _, idx in _pad_batches(xs, None, order, 256):
                prob = torch.sigmoid(self.module_(xb)).numpy()
                for j, i in enumerate(idx):
                    s = sl[i]
                    p[s] = prob[j, : s.stop - s.start]
        return np.column_stack([1.0 - p, p])

    def predict(self, X, groups=None) -> np.ndarray:
        return self.classes_[(self.predict_proba(X, groups)[:, 1] > 0.5).astype(int)]

    def __getstate__(self):
        # pickle the module as a state dict (portable, small)
        state = self.__dict__.copy()
        if "module_" in state:
            state["module_"] = {k: v.clone() for k, v in self.module_.state_dict().items()}
        return state

    def __setstate__(self, state):
        module_state = state.pop("module_", None)
        self.__dict__.update(state)
        if module_state is not None:
            self.module_ = _make_net(self.n_features_in_, self.hidden_size, self.num_layers)
            self.module_.load_state_dict(module_state)
            self.module_.eval()


# --------------------------------------------------------------------------------------------
# engagement baseline (training-free)
# --------------------------------------------------------------------------------------------

def engagement_score(x, y, head_yaw, *, max_distance_m: float = 4.0,
                     field_of_view_rad: float = math.radians(60.0)) -> np.ndarray:
    """Webb-Lemaignan visual social engagement S_AB in [0, 1], per sample (planar form).

    Follows ROS4HRI ``hri_engagement`` (``PersonEngagement.assess_engagement``), with A the
    person and B the robot, both "looking" along their heading in the horizontal plane:

    * gaze_AB = max(0, 1 - |y_B| / (tan(fov) * x_B)) if x_B > 0 else 0, with (x_B, y_B) the
      robot's position in the person's head frame (head yaw ``head_yaw``);
    * gaze_BA = max(0, 1 - |y_A| / (tan(fov) * x_A)) if x_A > 0 else 0, with (x_A, y_A) =
      (x, y) the person's position in the robot frame (robot looks along +x);
    * log_d = log(d_max + 1 - d) / log(d_max + 1) (1 at d = 0, 0 at d = d_max), counted only
      when x_A > 0; persons beyond d_max score 0;
    * S = min(1, gaze_AB * gaze_BA * log_d).

    Parameters
    ----------
    x, y : person position in the robot frame, metres.
    head_yaw : head orientation in the robot frame, radians (counter-clockwise from +x).
    max_distance_m : d_max, metres (ROS4HRI default 4 m).
    field_of_view_rad : the ``field_of_view`` parameter of ROS4HRI (default 60 deg), used as
        ``tan(fov)`` exactly as there.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    th = np.asarray(head_yaw, dtype=float)
    d = np.hypot(x, y)
    tan_fov = math.tan(field_of_view_rad)
    # robot (origin) in the person's head frame: rotate (-x, -y) by -head_yaw
    c, s = np.cos(th), np.sin(th)
    xb = -x * c - y * s
    yb = x * s - y * c
    with np.errstate(divide="ignore", invalid="ignore"):
        gaze_ab = np.where(xb > 0, np.maximum(0.0, 1.0 - np.abs(yb) / (tan_fov * xb)), 0.0)
        gaze_ba = np.where(x > 0, np.maximum(0.0, 1.0 - np.abs(y) / (tan_fov * x)), 0.0)
        log_d = np.where((x > 0) & (d <= max_distance_m),
                         np.log(np.maximum(max_distance_m + 1.0 - d, 1.0))
                         / math.log(max_distance_m + 1.0), 0.0)
    score = np.minimum(1.0, gaze_ab * gaze_ba * log_d)
    return np.where(d > max_distance_m, 0.0, score)


class EngagementScore(ClassifierMixin, BaseEstimator):
    """Training-free baseline: P(interacts) := the visual social engagement score.

    Expects the columns of feature set f5 (or f6, whose first six columns are f5's):
    ``x, y, sin_torso_yaw, cos_torso_yaw, sin_head_yaw, cos_head_yaw``. ``fit`` only records
    the classes; nothing is learnt. See :func:`engagement_score`.

    Parameters
    ----------
    max_distance_m : d_max, metres.
    field_of_view_deg : ROS4HRI ``field_of_view``, degrees.
    """

    is_sequence_model = False

    def __init__(self, max_distance_m: float = 4.0, field_of_view_deg: float = 60.0):
        self.max_distance_m = max_distance_m
        self.field_of_view_deg = field_of_view_deg

    @staticmethod
    def _cols(X):
        X = _check_Xy(X)
        if X.shape[1] < 6:
            raise ValueError("EngagementScore needs feature set f5 (x, y, sin/cos torso yaw, "
                             f"sin/cos head yaw) or f6; got {X.shape[1]} columns")
        return X

    def fit(self, X, y=None, groups=None, sample_weight=None):
        """Records the classes; ``y``, ``groups`` and ``sample_weight`` are ignored."""
        X = self._cols(X)
        self.classes_ = np.array([0, 1])
        self.n_features_in_ = X.shape[1]
        return self

    def predict_proba(self, X, groups=None) -> np.ndarray:
        check_is_fitted(self, "classes_")
        X = self._cols(X)
        s = engagement_score(X[:, 0], X[:, 1], np.arctan2(X[:, 4], X[:, 5]),
                             max_distance_m=self.max_distance_m,
                             field_of_view_rad=math.radians(self.field_of_view_deg))
        return np.column_stack([1.0 - s, s])

    def predict(self, X, groups=None) -> np.ndarray:
        return (self.predict_proba(X)[:, 1] > 0.5).astype(int)


# --------------------------------------------------------------------------------------------
# cached fits (the online collector's retraining)
# --------------------------------------------------------------------------------------------

def _fit_estimator(key: str, estimator, X, y, groups, sample_weight):
    m = clone(estimator)
    return m.fit(X, y, groups=groups, sample_weight=sample_weight)


def fit_cached(estimator, X, y, groups=None, sample_weight=None, *, cache=True):
    """``clone(estimator).fit(X, y, groups=groups, sample_weight=sample_weight)``, cached on
    disk (joblib.Memory under ``CACHE_DIR/fits``, or the directory ``cache``; False: no
    cache) by the estimator's class and parameters, the inputs and the source of this module:
    a second identical fit (e.g. a report re-render, or a notebook re-training what another
    already trained) loads the fitted model instead of training it again. Fits are seeded, so
    the loaded model is the one the fit would give."""
    import hashlib
    from pathlib import Path

    import joblib

    if cache is False or cache is None:
        return _fit_estimator("", estimator, X, y, groups, sample_weight)
    from .config import CACHE_DIR

    src = hashlib.sha1(Path(__file__).read_bytes()).hexdigest()[:12]
    key = joblib.hash((src, type(estimator).__name__, estimator.get_params(deep=True),
                       np.asarray(X), np.asarray(y), None if groups is None else np.asarray(groups),
                       None if sample_weight is None else np.asarray(sample_weight)))
    mem = joblib.Memory(Path(CACHE_DIR if cache is True else cache) / "fits", verbose=0)
    fn = mem.cache(_fit_estimator, ignore=["estimator", "X", "y", "groups", "sample_weight"])
    return fn(key, estimator, X, y, groups, sample_weight)


# --------------------------------------------------------------------------------------------
# control: random scores
# --------------------------------------------------------------------------------------------

class RandomScore(ClassifierMixin, BaseEstimator):
    """Control model: P(interacts) drawn uniformly from [0, 1] for every row, seeded.

    It learns nothing and sees nothing: any claim that also holds for these scores is not
    informative (e.g. a max-over-sequence AUROC above 0.5 when positive and negative sequences
    differ in length). ``predict_proba`` of the same rows with the same seed is the same.
    """

    is_sequence_model = False

    def __init__(self, seed: int = 0):
        self.seed = seed

    def fit(self, X, y=None, groups=None, sample_weight=None):
        X = _check_Xy(X)
        self.classes_ = np.array([0, 1])
        self.n_features_in_ = X.shape[1]
        return self

    def predict_proba(self, X, groups=None) -> np.ndarray:
        check_is_fitted(self, "classes_")
        X = _check_Xy(X)
        # the stream depends on the seed and the rows' content, so every fold gets its own
        h = int(np.frombuffer(np.ascontiguousarray(X[: min(len(X), 64)]).tobytes(),
                              dtype=np.uint8).sum()) if len(X) else 0
        p = np.random.default_rng([int(self.seed), len(X), h]).uniform(0.0, 1.0, len(X))
        return np.column_stack([1.0 - p, p])

    def predict(self, X, groups=None) -> np.ndarray:
        return (self.predict_proba(X)[:, 1] > 0.5).astype(int)


# --------------------------------------------------------------------------------------------
# factory
# --------------------------------------------------------------------------------------------

def make_model(name: str, *, seed: int = 0, **params: Any):
    """A fresh, unfitted model by name.

    Parameters
    ----------
    name : one of ``lc, rf, mlp, lstm, engagement``, or ``random`` (the control of
        :class:`RandomScore`).
    seed : random seed (ignored by ``engagement``).
    **params : hyper-parameters passed to the underlying estimator (sklearn's
        ``LogisticRegression``/``RandomForestClassifier``/``MLPClassifier``, or
        :class:`LSTMClassifier`/:class:`EngagementScore`), overriding the defaults here.
    """
    key = str(name).lower()
    if key == "lc":
        return _lc(seed, **params)
    if key == "rf":
        return _rf(seed, **params)
    if key == "mlp":
        return _mlp(seed, **params)
    if key == "lstm":
        return LSTMClassifier(seed=seed, **params)
    if key == "engagement":
        return EngagementScore(**params)
    if key == "random":
        return RandomScore(seed=seed, **params)
    raise ValueError(f"unknown model {name!r}; valid names: {', '.join(MODEL_NAMES)}")
