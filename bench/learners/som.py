"""Kohonen self-organising map (Pugach et al. III-B.1, eqs. 3-5), scikit-learn style.

Distance d_i = ||x - w_i|| (eq. 3); the winner i* = argmin d_i and its neighbours move toward x,
w_i += eps(t) h(i, i*, t) (x - w_i) (eq. 4), with a Gaussian neighbourhood on the map grid whose radius
and learning rate decay exponentially; each neuron outputs y_i = 1 / (1 + d_i) (eq. 5).
"""

from __future__ import annotations

import numpy as np


class KohonenSOM:
    """A rows x cols map of neurons with weight vectors in the input space."""

    def __init__(
        self,
        n_rows: int = 16,
        n_cols: int = 16,
        *,
        learning_rate: float = 0.5,
        final_learning_rate: float = 0.01,
        radius: float | None = None,
        final_radius: float = 1.0,
        n_epochs: int = 3,
        max_samples: int = 20_000,
        random_state: int | None = 0,
    ):
        self.n_rows = n_rows
        self.n_cols = n_cols
        self.learning_rate = learning_rate
        self.final_learning_rate = final_learning_rate
        self.radius = radius
        self.final_radius = final_radius
        self.n_epochs = n_epochs
        self.max_samples = max_samples
        self.random_state = random_state

    @property
    def n_neurons(self) -> int:
        return self.n_rows * self.n_cols

    def _grid(self) -> np.ndarray:
        rows, cols = np.divmod(np.arange(self.n_neurons), self.n_cols)
        return np.column_stack([rows, cols]).astype(float)

    def _initialise(self, X: np.ndarray) -> np.random.Generator:
        """Weights from random samples of X; returns the generator for the rest of the fit."""
        rng = np.random.default_rng(self.random_state)
        self.weights_ = X[rng.choice(len(X), self.n_neurons, replace=len(X) < self.n_neurons)].copy()
        self.grid_ = self._grid()
        self.n_seen_ = 0
        return rng

    def fit(self, X: np.ndarray) -> KohonenSOM:
        """Initialise from random samples and train n_epochs passes, each over at most max_samples
        samples of X drawn without replacement (all of X, shuffled, when it is smaller)."""
        X = np.asarray(X, dtype=float)
        rng = self._initialise(X)
        per_epoch = min(len(X), self.max_samples)
        self._total_steps = self.n_epochs * per_epoch
        for _ in range(self.n_epochs):
            self.partial_fit(X[rng.permutation(len(X))[:per_epoch]])
        return self

    def partial_fit(self, X: np.ndarray) -> KohonenSOM:
        """One online pass of eq. (4) over X, in order, continuing the decay schedule."""
        X = np.asarray(X, dtype=float)
        if not hasattr(self, "weights_"):
            self._initialise(X)
            self._total_steps = len(X)
        total = max(self._total_steps, 1)
        start_radius = self.radius if self.radius is not None else max(self.n_rows, self.n_cols) / 2.0
        w = self.weights_
        grid = self.grid_
        w_sq = np.einsum("ij,ij->i", w, w)  # kept current: argmin ||w - x||^2 = argmin (|w|^2 - 2 w.x)
        for x in X:
            progress = min(self.n_seen_ / total, 1.0)
            eps = self.learning_rate * (self.final_learning_rate / self.learning_rate) ** progress
            sigma = start_radius * (self.final_radius / start_radius) ** progress
            winner = int(np.argmin(w_sq - 2.0 * (w @ x)))
            grid_d2 = np.sum((grid - grid[winner]) ** 2, axis=1)
            h = np.exp(-grid_d2 / (2.0 * sigma * sigma))
            near = np.flatnonzero(h > 1e-4)  # update only where the neighbourhood is not negligible
            if near.size == len(w):
                w += (eps * h)[:, None] * (x - w)
                w_sq = np.einsum("ij,ij->i", w, w)
            else:
                moved = w[near] + (eps * h[near])[:, None] * (x - w[near])
                w[near] = moved
                w_sq[near] = np.einsum("ij,ij->i", moved, moved)
            self.n_seen_ += 1
        return self

    def distances(self, X: np.ndarray) -> np.ndarray:
        """Eq. (3): Euclidean distance of each sample to each neuron, (n_samples, n_neurons)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        cached = getattr(self, "_w_sq", None)
        if cached is None or cached[0] is not self.weights_ or cached[1] != self.n_seen_:
            cached = (self.weights_, self.n_seen_, np.einsum("ij,ij->i", self.weights_, self.weights_))
            self._w_sq = cached  # recomputed when the weights were replaced or trained further
        d2 = np.einsum("ij,ij->i", X, X)[:, None] - 2.0 * X @ self.weights_.T + cached[2][None, :]
        return np.sqrt(np.maximum(d2, 0.0))

    def transform(self, X: np.ndarray) -> np.ndarray:
        """Eq. (5): neuron outputs y = 1 / (1 + d), (n_samples, n_neurons)."""
        return 1.0 / (1.0 + self.distances(X))

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Index of the winning neuron of each sample."""
        return np.argmin(self.distances(X), axis=1)

    def quantization_error(self, X: np.ndarray) -> float:
        """Mean distance of samples to their winning neuron."""
        return float(np.mean(np.min(self.distances(X), axis=1)))

    def topographic_error(self, X: np.ndarray) -> float:
        """Fraction of samples whose best and second-best neurons are not neighbours on the grid
        (8-neighbourhood)."""
        order = np.argsort(self.distances(X), axis=1)[:, :2]
        a, b = self.grid_[order[:, 0]], self.grid_[order[:, 1]]
        return float(np.mean(np.max(np.abs(a - b), axis=1) > 1.0))
