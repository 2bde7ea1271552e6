"""Least-mean-squares neurons (Pugach et al. III-B.2, eqs. 6-7, Widrow-Hoff), scikit-learn style.

Y_j = f(sum_i W_ij X_i) with f the identity (eq. 7, "the unitary function"); learning moves the weights
along the error, W_ij += mu(t) (D_j - Y_j) X_i / ||X||^2 (eq. 6 in its Widrow-Hoff form with the input
factor, normalised by the input's energy so that one rate suits any input scale), online over samples,
the rate mu(t) decaying per epoch.
"""

from __future__ import annotations

import numpy as np


class LMSNeurons:
    """n_outputs linear neurons over n_inputs, trained online on (X, D) pairs."""

    def __init__(
        self, *, learning_rate: float = 0.05, decay: float = 0.7, n_epochs: int = 6, random_state: int | None = 0
    ):
        self.learning_rate = learning_rate
        self.decay = decay
        self.n_epochs = n_epochs
        self.random_state = random_state

    def fit(self, X: np.ndarray, D: np.ndarray) -> LMSNeurons:
        """Start from zero weights and train n_epochs shuffled passes; errors_ holds each epoch's RMS."""
        X, D = np.asarray(X, dtype=float), np.asarray(D, dtype=float)
        self._initialise(X, D)
        rng = np.random.default_rng(self.random_state)
        energy = _energies(X)
        rate = self.learning_rate
        for _ in range(self.n_epochs):
            order = rng.permutation(len(X))
            self._online_pass(X, D, order, rate / (energy[order] + 1e-12))
            self.errors_.append(float(np.sqrt(np.mean((self.predict(X) - D) ** 2))))
            rate *= self.decay
        return self

    def partial_fit(self, X: np.ndarray, D: np.ndarray) -> LMSNeurons:
        """One online pass at the current rate (learning_rate before any fit)."""
        X, D = np.asarray(X, dtype=float), np.asarray(D, dtype=float)
        if not hasattr(self, "weights_"):
            self._initialise(X, D)
        self._online_pass(X, D, np.arange(len(X)), self.learning_rate / (_energies(X) + 1e-12))
        return self

    def _initialise(self, X: np.ndarray, D: np.ndarray) -> None:
        self.weights_ = np.zeros((X.shape[1], D.shape[1]))
        self.errors_: list[float] = []

    def _online_pass(self, X: np.ndarray, D: np.ndarray, order: np.ndarray, steps: np.ndarray) -> None:
        """Eq. (6) for the samples X[order], one after the other: W += step (D - X W) outer X, with step the
        normalised rate of each (NLMS: stable for any input scale; rate in (0, 2)). Preallocated buffers, the
        same arithmetic as the plain rule, so the same weights bit for bit (the oracle is in tests/test_skin.py)."""
        w = self.weights_
        prediction, error = np.empty(w.shape[1]), np.empty((1, w.shape[1]))
        update = np.empty_like(w)
        columns = X[:, :, None]  # each sample as a column: x e^T is a product over a length-1 axis, no sum
        for i, step in zip(order.tolist(), steps.tolist(), strict=True):
            np.dot(X[i], w, out=prediction)
            np.subtract(D[i], prediction, out=error[0])
            np.dot(columns[i], error, out=update)  # the outer product x e^T: each entry the one product x_i e_j
            update *= step
            w += update

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Eq. (7): outputs Y = X W, (n_samples, n_outputs)."""
        return np.atleast_2d(np.asarray(X, dtype=float)) @ self.weights_


def _energies(X: np.ndarray) -> np.ndarray:
    """||x||^2 of each sample, eq. (6)'s normaliser: the same dot product per sample as the plain rule takes."""
    return np.array([x @ x for x in X])
