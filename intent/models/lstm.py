"""The sequence model of the paper (sec. 3.3): a causal LSTM classifier, in PyTorch.

:class:`LSTMClassifier`: 2 stacked LSTM layers with a 10-d hidden state, a linear read-out and
a sigmoid at every time step (causal: the probability at a sample depends on that sample and
the earlier ones of its sequence only). torch is imported on first use (``import intent`` and
``import intent.models`` stay light).
"""
from __future__ import annotations

import copy
import math
import time

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.preprocessing import StandardScaler
from sklearn.utils.validation import check_is_fitted

from .inputs import binary_classes, check_weights, check_Xy, sequence_slices

__all__ = ["LSTMClassifier", "loss_window", "n_parameters", "make_net"]


def n_parameters(module) -> int:
    """Number of trainable parameters of a torch module."""
    return int(sum(p.numel() for p in module.parameters() if p.requires_grad))



def _torch():
    import torch  # local import: importing intent must not pay for torch
    return torch


def make_net(input_size: int, hidden_size: int, num_layers: int):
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

    def _training_sequences(self, X, y, groups, sample_weight):
        """Check the inputs, fit the scaler (on the weighted rows) and cut the training window
        of each sequence (:func:`loss_window`): lists of scaled features, labels and weights
        (None: all ones) per kept sequence, float32."""
        X, y = check_Xy(X, y)
        w = check_weights(sample_weight, len(X))
        self.classes_ = binary_classes(y if w is None else y[w > 0])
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
        return xs, ys, ws

    def _schedule(self, opt, n_train_sequences: int):
        """``(epoch_limit, lr scheduler, patience)`` of a training set of that many sequences
        (stretched on small sets, see ``min_updates``)."""
        torch = _torch()
        n_batches = max(1, math.ceil(n_train_sequences / self.batch_size))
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
        return epoch_limit, sched, patience

    def _train_epochs(self, train_batches, va_b, rng, opt, sched, epoch_limit: int,
                      patience: int) -> None:
        """The epoch loop: ``train_batches()`` draws each epoch's batches; stops early on the
        validation loss ``va_b`` and keeps the best epoch's weights in ``module_``."""
        best, best_state, bad = math.inf, None, 0
        self.history_ = []
        self.best_epoch_ = 0
        self.hit_cap_ = True
        for epoch in range(1, epoch_limit + 1):
            te = time.perf_counter()
            lr_now = float(opt.param_groups[0]["lr"])
            self.module_.train()
            tr_b = train_batches()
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

    # -- API ---------------------------------------------------------------------------------
    def fit(self, X, y, groups=None, sample_weight=None):
        torch = _torch()
        t0 = time.perf_counter()
        xs, ys, ws = self._training_sequences(X, y, groups, sample_weight)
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
            self.module_ = make_net(self.n_features_in_, self.hidden_size, self.num_layers)
            _seeded_init(self.module_, self.seed)
            va_b = _pad_batches(xs, ys, va_sorted, 4 * self.batch_size, ws) if n_val else []
            opt = torch.optim.Adam(self.module_.parameters(), lr=self.lr,
                                   weight_decay=self.weight_decay)
            epoch_limit, sched, patience = self._schedule(opt, len(tr_idx))
            self._train_epochs(buckets, va_b, rng, opt, sched, epoch_limit, patience)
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
        X = check_Xy(X)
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
            self.module_ = make_net(self.n_features_in_, self.hidden_size, self.num_layers)
            self.module_.load_state_dict(module_state)
            self.module_.eval()

