"""Child process of tests/arithmetic: a short LSTM fit and an MLP fit on fixed synthetic
sequences; prints one JSON line with the SHA-1 of their predicted probabilities (their bits)
and the arithmetic in effect. Imports intent first, as every entry point of the package does."""
import hashlib
import json

import intent  # noqa: F401  (first: pins the arithmetic before numpy and torch load)
from intent import arithmetic
from intent.models import make_model

import numpy as np


def _bits(a) -> str:
    return hashlib.sha1(np.ascontiguousarray(a, dtype=np.float64).tobytes()).hexdigest()[:16]


def main() -> None:
    rng = np.random.default_rng(7)
    n_seq, steps = 40, 30
    X = rng.normal(size=(n_seq * steps, 6))
    groups = np.repeat(np.arange(n_seq), steps)
    y = np.repeat(rng.random(n_seq) < 0.5, steps).astype(int)
    X[y == 1, 0] += 0.4                       # a weak, learnable cue
    lstm = make_model("lstm", seed=0, max_epochs=2).fit(X, y, groups=groups)
    mlp = make_model("mlp", seed=0, max_iter=30).fit(X, y, groups=groups)
    st = arithmetic.status()
    print(json.dumps({"lstm": _bits(lstm.predict_proba(X, groups=groups)[:, 1]),
                      "mlp": _bits(mlp.predict_proba(X)[:, 1]),
                      "mode": st["mode"], "effective": st["effective"],
                      "in_effect": st["in_effect"]}))


if __name__ == "__main__":
    main()
