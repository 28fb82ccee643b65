"""The model engines of the online predictor: one time step for a batch of people.

* :class:`NumpyLSTM` -- a fitted `intent.models.LSTMClassifier` stepped in numpy, its hidden
  state kept per track slot.
* :class:`StaticEngine` -- a static (per-sample) model: no state.
* :func:`make_engine` -- the engine a fitted estimator needs.

Both have the same interface: ``alloc(cap)``, ``grow(cap)``, ``reset(slots)``,
``state_bytes()`` and ``step(X, slots) -> probability (m,)``.
"""
from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["NumpyLSTM", "StaticEngine", "make_engine"]


class NumpyLSTM:
    """One time step of a fitted `intent.models.LSTMClassifier`, for a batch of people, in numpy.

    The torch weights are copied once. The input scaler is folded into the first layer, the
    two biases are summed, and the input/forget/output gate rows are pre-scaled by 1/2 so that
    ``sigmoid(z) = (1 + tanh(z/2)) / 2`` and ``tanh(z)`` come out of *one* ``tanh`` over all
    four gates: per layer one matmul ``[x, h] @ W`` and one ``tanh``. The state lives in
    per-layer buffers ``[input | h]`` of shape (capacity, in + H) so that a layer's input is a
    view (no concatenation) when the people of a frame occupy contiguous slots.

    ``dtype`` float32 (default, like torch) is about 3x faster than float64; both equal
    ``LSTMClassifier.predict_proba`` to about 1e-6.
    """

    def __init__(self, estimator: Any, dtype: Any = np.float32):
        module = getattr(estimator, "module_", None)
        scaler = getattr(estimator, "scaler_", None)
        lstm = getattr(module, "lstm", None)
        head = getattr(module, "head", None)
        if lstm is None or head is None or scaler is None:
            raise TypeError(
                f"{type(estimator).__name__} is not a fitted LSTMClassifier (needs scaler_ and "
                "module_.lstm / module_.head)")
        if lstm.bidirectional or getattr(lstm, "proj_size", 0) or not lstm.batch_first \
                or not lstm.bias:
            raise TypeError("NumpyLSTM supports a unidirectional batch_first LSTM with biases")
        self.dtype = np.dtype(dtype)
        H, L = int(lstm.hidden_size), int(lstm.num_layers)
        mean = np.asarray(scaler.mean_, float)
        scale = np.asarray(scaler.scale_, float)
        gate_scale = np.ones(4 * H)
        gate_scale[: 2 * H] = 0.5          # torch gate order: i, f, g, o
        gate_scale[3 * H:] = 0.5
        self.W: list[np.ndarray] = []
        self.b: list[np.ndarray] = []
        self.n_in: list[int] = []
        sd = {k: v.detach().cpu().double().numpy() for k, v in lstm.state_dict().items()}
        for layer in range(L):
            w_ih = sd[f"weight_ih_l{layer}"]
            w_hh = sd[f"weight_hh_l{layer}"]
            b = sd[f"bias_ih_l{layer}"] + sd[f"bias_hh_l{layer}"]
            if layer == 0:                 # fold (x - mean) / scale into the first layer
                b = b - w_ih @ (mean / scale)
                w_ih = w_ih / scale[None, :]
            W = np.concatenate([w_ih, w_hh], axis=1) * gate_scale[:, None]
            self.W.append(np.ascontiguousarray(W.T, dtype=self.dtype))   # (in + H, 4H)
            self.b.append((b * gate_scale).astype(self.dtype))
            self.n_in.append(int(w_ih.shape[1]))
        hsd = {k: v.detach().cpu().double().numpy() for k, v in head.state_dict().items()}
        self.w_head = (0.5 * hsd["weight"].reshape(-1)).astype(self.dtype)   # (H,)
        self.b_head = self.dtype.type(0.5 * float(hsd["bias"].reshape(-1)[0]))
        self.hidden_size, self.num_layers = H, L
        self.n_features = self.n_in[0]
        self.alloc(1)

    def alloc(self, cap: int) -> None:
        """(Re)allocate zero state for ``cap`` slots."""
        H = self.hidden_size
        self.buf = [np.zeros((cap, n + H), self.dtype) for n in self.n_in]
        self.c = [np.zeros((cap, H), self.dtype) for _ in self.n_in]

    def grow(self, cap: int) -> None:
        """Enlarge the state to ``cap`` slots, keeping the existing ones."""
        old_buf, old_c = self.buf, self.c
        n = old_buf[0].shape[0]
        self.alloc(cap)
        for a, b in zip(self.buf, old_buf):
            a[:n] = b
        for a, b in zip(self.c, old_c):
            a[:n] = b

    def reset(self, slots) -> None:
        """Zero the hidden and cell state of ``slots`` (a new sequence)."""
        for a in self.buf:
            a[slots] = 0
        for a in self.c:
            a[slots] = 0

    def hidden(self, slot: int) -> np.ndarray:
        """(L, H) hidden state of one slot (for inspection)."""
        return np.stack([b[slot, n:] for b, n in zip(self.buf, self.n_in)])

    def state_bytes(self) -> int:
        """Bytes of state per slot."""
        return sum(b.shape[1] for b in self.buf) * self.dtype.itemsize \
            + sum(c.shape[1] for c in self.c) * self.dtype.itemsize

    def step(self, X: np.ndarray, slots) -> np.ndarray:
        """Advance ``slots`` (index array or slice) one step with raw features ``X`` (m, k).

        Returns the probability of interaction at this step, shape (m,), float64.
        """
        H = self.hidden_size
        L = self.num_layers
        buf = self.buf
        buf[0][slots, : self.n_in[0]] = X
        hn = None
        for layer in range(L):
            n_in = self.n_in[layer]
            z = buf[layer][slots] @ self.W[layer]
            z += self.b[layer]
            np.tanh(z, out=z)
            # sigmoid(a) = 0.5 * (1 + tanh(a / 2)); the 1/2 is in the weights already
            z[:, :2 * H] += 1.0
            z[:, 3 * H:] += 1.0
            cl = z[:, H:2 * H] * self.c[layer][slots]
            cl += z[:, :H] * z[:, 2 * H:3 * H]
            cl *= 0.5
            self.c[layer][slots] = cl
            hn = np.tanh(cl, out=cl)
            hn *= z[:, 3 * H:]
            hn *= 0.5
            buf[layer][slots, n_in:] = hn
            if layer + 1 < L:
                buf[layer + 1][slots, :H] = hn
        return (0.5 + 0.5 * np.tanh(hn @ self.w_head + self.b_head)).astype(np.float64)


class StaticEngine:
    """A static (per-sample) model: the probability of a step depends on that step only."""

    def __init__(self, estimator: Any):
        self.estimator = estimator

    def alloc(self, cap):
        pass

    def grow(self, cap):
        pass

    def reset(self, slots):
        pass

    def state_bytes(self) -> int:
        return 0

    def step(self, X, slots):
        return np.asarray(self.estimator.predict_proba(X), dtype=np.float64)[:, 1]


# ------------------------------------------------------------------------------------------
# per-frame input


def make_engine(estimator: Any, n_features: int, feature_set_name: str, dtype: Any = np.float32):
    """The engine of ``estimator``: `NumpyLSTM` for a sequence model (its input width checked
    against the ``n_features`` columns of feature set ``feature_set_name``), else
    `StaticEngine` (needs ``predict_proba``)."""
    if getattr(estimator, "is_sequence_model", False):
        engine = NumpyLSTM(estimator, dtype=dtype)
        if engine.n_features != n_features:
            raise ValueError(
                f"the model takes {engine.n_features} inputs but feature set "
                f"{feature_set_name} has {n_features}")
        return engine
    if not hasattr(estimator, "predict_proba"):
        raise TypeError(f"{type(estimator).__name__} has no predict_proba")
    return StaticEngine(estimator)
