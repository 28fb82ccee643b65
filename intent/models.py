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
    "RandomScore",
    "engagement_score", "sequence_slices", "n_parameters",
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
        """Fit on the rows of ``X``; rows with ``sample_weight == 0`` (the history of a positive
        sequence, see :func:`intent.label_by_distance`) are left out."""
        X, y = _check_Xy(X, y)
        if sample_weight is not None:
            keep = np.asarray(sample_weight, dtype=float).ravel() > 0
            if len(keep) != len(X):
                raise ValueError(f"X has {len(X)} rows but sample_weight has {len(keep)}")
            X, y = X[keep], y[keep]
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
            # the MLP's epoch cap is a deliberate budget, not a failure
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.pipeline_ = Pipeline(steps + [("clf", est)]).fit(X, y.astype(int))
        self.n_features_in_ = X.shape[1]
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


def _mlp(seed: int, **params) -> StaticClassifier:
    # Paper: 2 hidden layers of 30 sigmoid units (~1.2k parameters). Adam on mini-batches of
    # 250 samples, at most 15 epochs (a fixed budget), early stopping on a 10% validation
    # split of the training rows.
    outer, params = _split_params(params)
    kw = dict(hidden_layer_sizes=(30, 30), activation="logistic", batch_size=250,
              learning_rate_init=1e-2, max_iter=15, early_stopping=True,
              validation_fraction=0.1, n_iter_no_change=3, tol=1e-4)
    kw.update(params)
    return StaticClassifier(MLPClassifier(random_state=seed, **kw), seed=seed,
                            **{"max_train_samples": STATIC_MAX_TRAIN_SAMPLES, **outer})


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


def _pad_batches(seqs_X, seqs_y, order, batch_size: int, seqs_w=None):
    """Group sequences (indices ``order``, sorted by length) into zero-padded batches.

    Returns a list of (x (B, L, k) float32, y (B, L) float32, mask (B, L) bool, idx) tensors.
    Padding goes after the end of each sequence; the network is causal, so padding never
    changes the outputs at real steps, and the mask keeps it out of the loss. With ``seqs_w``
    (per-step weights of each sequence) the mask is also False where the weight is 0 (history
    steps: fed through the network, out of the loss).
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
        mb = np.zeros((len(idx), L), dtype=bool)
        for j, i in enumerate(idx):
            n = lens[j]
            xb[j, :n] = seqs_X[i]
            if seqs_y is not None:
                yb[j, :n] = seqs_y[i]
            mb[j, :n] = True if seqs_w is None else (seqs_w[i] > 0)
        batches.append((torch.from_numpy(xb), torch.from_numpy(yb), torch.from_numpy(mb),
                        np.asarray(idx)))
    return batches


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

    Trained with binary cross-entropy on every time step of zero-padded, length-bucketed
    batches of whole sequences (Adam), early-stopped on the validation loss of a held-out
    fraction of the training sequences; seeded and CPU-only.

    Parameters
    ----------
    hidden_size, num_layers : LSTM size (paper: 10 and 2; ~1.6k parameters with 6 inputs).
    lr : Adam learning rate of the first epoch.
    lr_decay : the learning rate is multiplied by this after every epoch (exponential decay;
        by ``lr_decay ** (max_epochs / epoch_limit)`` when the epoch limit is raised).
    batch_size : sequences per mini-batch.
    max_epochs : upper bound on passes over the training sequences, raised for small training
        sets to ``ceil(min_updates / batches per epoch)``.
    min_updates : gradient updates the epoch limit allows at least (small data sets need
        more epochs: ~9 batches per epoch for one SSL "day").
    patience : stop after this many epochs without a validation-loss improvement
        (> ``min_delta``; stretched like the epoch limit); the best epoch's weights are kept.
    val_fraction : fraction of training sequences held out for early stopping (none when
        fewer than 10 sequences; then all ``max_epochs`` run).
    weight_decay : Adam L2 penalty.
    grad_clip : gradient-norm clip.
    max_train_steps : train on the first ``max_train_steps`` steps of each training sequence
        (200 = 20 s at 10 Hz; None = whole sequences). The network is causal, so this drops
        the later steps of very long sequences (people lingering for minutes) from the loss
        without changing anything about the earlier ones; prediction covers whole sequences.
    length_jitter : width of the uniform jitter added to log(length) when batches are drawn
        each epoch (0.3: sequences within a factor ~1.35 of length share batches).
    seed : seeds the validation split, the initial weights and the batch order.
    n_threads : torch intra-op threads during fit/predict (1 is fastest for this small net).

    Attributes after fit
    --------------------
    scaler_ : fitted ``StandardScaler`` on the input features.
    module_ : torch module with ``lstm`` (``torch.nn.LSTM``, batch_first) and ``head``
        (``torch.nn.Linear(hidden_size, 1)``); probability at step i is
        ``sigmoid(head(lstm(scaled x[:i+1]))[-1])``.
    history_ : list of dicts per epoch: ``epoch, train_loss, val_loss, seconds``.
    best_epoch_ : epoch whose weights were kept.
    n_train_samples_ : samples (time steps) the loss was computed on per epoch.
    fit_seconds_ : wall time of fit, seconds.
    """

    is_sequence_model = True

    def __init__(self, hidden_size: int = 10, num_layers: int = 2, lr: float = 3e-2,
                 batch_size: int = 32, max_epochs: int = 6, min_updates: int = 300,
                 patience: int = 2, lr_decay: float = 0.6,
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
        torch = _torch()
        bce = torch.nn.functional.binary_cross_entropy_with_logits
        total, count = 0.0, 0
        seq = order if order is not None else range(len(batches))
        for bi in seq:
            xb, yb, mb, _ = batches[bi]
            if train:
                opt.zero_grad()
                logits = self.module_(xb)
                loss = bce(logits[mb], yb[mb])
                loss.backward()
                if self.grad_clip:
                    torch.nn.utils.clip_grad_norm_(self.module_.parameters(), self.grad_clip)
                opt.step()
            else:
                with torch.no_grad():
                    logits = self.module_(xb)
                    loss = bce(logits[mb], yb[mb])
            n = int(mb.sum())
            total += float(loss.detach()) * n
            count += n
        return total / max(count, 1)

    # -- API ---------------------------------------------------------------------------------
    def fit(self, X, y, groups=None, sample_weight=None):
        """Fit on whole sequences. ``sample_weight`` (per row, >= 0): rows of weight 0 are fed
        through the network as history but left out of the training and validation loss."""
        import time
        torch = _torch()
        t0 = time.perf_counter()
        X, y = _check_Xy(X, y)
        w = (np.ones(len(X)) if sample_weight is None
             else np.asarray(sample_weight, dtype=float).ravel())
        if len(w) != len(X):
            raise ValueError(f"X has {len(X)} rows but sample_weight has {len(w)}")
        self.classes_ = _binary_classes(y[w > 0])
        self.n_features_in_ = X.shape[1]
        self.scaler_ = StandardScaler().fit(X[w > 0])
        Xs = self.scaler_.transform(X).astype(np.float32)
        sl, xs, ys = self._split(Xs, groups, y.astype(np.float32))
        ws = [w[s] for s in sl]
        # causal truncation: a sequence ends for training after its last weighted step (later
        # steps cannot change the loss), and after its first T weighted steps when
        # max_train_steps = T (the network sees exactly the same history up to there)
        T = int(self.max_train_steps) if self.max_train_steps else None
        ends = []
        for a in ws:
            on = np.flatnonzero(a > 0)
            end = int(on[-1]) + 1 if len(on) else 0
            if T is not None and len(on) > T:
                end = int(on[T - 1]) + 1
            ends.append(end)
        keep_seq = [i for i, e in enumerate(ends) if e > 0]
        xs = [xs[i][:ends[i]] for i in keep_seq]
        ys = [ys[i][:ends[i]] for i in keep_seq]
        ws = [ws[i][:ends[i]] for i in keep_seq]
        rng = np.random.default_rng(self.seed)
        n_seq = len(xs)
        perm = rng.permutation(n_seq)
        n_val = int(round(self.val_fraction * n_seq)) if n_seq >= 10 else 0
        val_idx, tr_idx = perm[:n_val], perm[n_val:]
        lengths = np.array([len(a) for a in xs])
        loglen = np.log(np.maximum(lengths, 1))

        def buckets():
            # length-bucketed batches, re-drawn every epoch: sequences sorted by log length
            # plus seeded jitter, so batches change between epochs while padding stays small
            key = loglen[tr_idx] + rng.uniform(0.0, self.length_jitter, len(tr_idx))
            return _pad_batches(xs, ys, tr_idx[np.argsort(key, kind="stable")],
                                self.batch_size, ws)

        va_sorted = val_idx[np.argsort(lengths[val_idx], kind="stable")]
        with _Threads(self.n_threads):
            torch.manual_seed(int(self.seed))
            self.module_ = _make_net(self.n_features_in_, self.hidden_size, self.num_layers)
            va_b = _pad_batches(xs, ys, va_sorted, 4 * self.batch_size, ws) if n_val else []
            opt = torch.optim.Adam(self.module_.parameters(), lr=self.lr,
                                   weight_decay=self.weight_decay)
            n_batches = max(1, math.ceil(len(tr_idx) / self.batch_size))
            epoch_limit = max(int(self.max_epochs),
                              math.ceil(int(self.min_updates or 0) / n_batches))
            self.epoch_limit_ = epoch_limit
            # when small data raise the epoch limit, decay and patience stretch with it: the
            # same total decay, and patience counted in the same number of updates
            stretch = epoch_limit / int(self.max_epochs)
            gamma = float(self.lr_decay or 1.0) ** (1.0 / stretch)
            sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=gamma)
            patience = max(int(self.patience), int(round(self.patience * stretch)))
            best, best_state, bad = math.inf, None, 0
            self.history_ = []
            self.best_epoch_ = 0
            for epoch in range(1, epoch_limit + 1):
                te = time.perf_counter()
                self.module_.train()
                tr_b = buckets()
                order = rng.permutation(len(tr_b))
                tr_loss = self._loss(tr_b, True, opt, order)
                self.module_.eval()
                va_loss = self._loss(va_b, False) if va_b else tr_loss
                sched.step()
                self.history_.append(dict(epoch=epoch, train_loss=tr_loss, val_loss=va_loss,
                                          seconds=time.perf_counter() - te))
                if getattr(self, "epoch_callback", None) is not None:  # progress (CLI)
                    self.epoch_callback(epoch, epoch_limit, tr_loss, va_loss)
                if va_loss < best - self.min_delta:
                    best, bad, self.best_epoch_ = va_loss, 0, epoch
                    best_state = copy.deepcopy(self.module_.state_dict())
                else:
                    bad += 1
                    if va_b and bad >= patience:
                        break
            if best_state is not None:
                self.module_.load_state_dict(best_state)
            self.module_.eval()
        self.n_train_samples_ = int(sum(float((ws[i] > 0).sum()) for i in tr_idx))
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
            for xb, _, mb, idx in _pad_batches(xs, None, order, 256):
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
