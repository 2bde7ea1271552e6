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
        """One online pass of eq. (4) over X, in order, continuing the decay schedule.

        A sample costs one matvec (the winner) and a few in-place passes over the rows from the first to the last
        neuron of the winner's neighbourhood (the grid is row-major, so they are one slice); a row in that slice
        but outside the neighbourhood gets a zero step and keeps its weights exactly. The arithmetic is the plain
        rule's, operation for operation: the weights are the same, bit for bit, as a per-neuron update
        (tests/test_skin.py keeps that plain loop as the oracle)."""
        X = np.asarray(X, dtype=float)
        if not hasattr(self, "weights_"):
            self._initialise(X)
            self._total_steps = len(X)
        total = max(self._total_steps, 1)
        start_radius = self.radius if self.radius is not None else max(self.n_rows, self.n_cols) / 2.0
        rate, rate_ratio = self.learning_rate, self.final_learning_rate / self.learning_rate
        radius_ratio = self.final_radius / start_radius
        w = self.weights_
        neg_grid_d2 = -self._grid_distances_sq()  # (n, n): minus the squared grid distance between neurons
        w_sq = np.einsum("ij,ij->i", w, w)  # kept current: argmin ||w - x||^2 = argmin (|w|^2 - 2 w.x)
        scores, h = np.empty(len(w)), np.empty(len(w))
        step = np.empty_like(w)
        seen = self.n_seen_
        for x in X:
            progress = min(seen / total, 1.0)
            eps = rate * rate_ratio**progress
            sigma = start_radius * radius_ratio**progress
            # eq. (3): the winner minimises |w|^2 - 2 w.x
            np.dot(w, x, out=scores)
            scores *= 2.0
            np.subtract(w_sq, scores, out=scores)
            winner = int(scores.argmin())
            # eq. (4): a Gaussian neighbourhood on the grid, h = exp(-d_grid^2 / (2 sigma^2)), negligible below 1e-4
            np.divide(neg_grid_d2[winner], 2.0 * sigma * sigma, out=h)
            np.exp(h, out=h)
            negligible = h <= 1e-4
            near = np.flatnonzero(~negligible)
            first, end = int(near[0]), int(near[-1]) + 1
            h *= eps
            h[negligible] = 0.0
            rows, moved = w[first:end], step[first:end]
            np.subtract(x, rows, out=moved)
            moved *= h[first:end, None]
            rows += moved  # w += eps h (x - w)
            w_sq[first:end] = np.einsum("ij,ij->i", rows, rows)
            seen += 1
        self.n_seen_ = seen
        return self

    def _grid_distances_sq(self) -> np.ndarray:
        """Squared distances between every two neurons on the map grid, (n_neurons, n_neurons)."""
        return np.sum((self.grid_[:, None, :] - self.grid_[None, :, :]) ** 2, axis=2)

    def distances(self, X: np.ndarray) -> np.ndarray:
        """Eq. (3): Euclidean distance of each sample to each neuron, (n_samples, n_neurons), from
        |x|^2 - 2 x.w + |w|^2 computed in place (one array of the result's size)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        cached = getattr(self, "_w_sq", None)
        if cached is None or cached[0] is not self.weights_ or cached[1] != self.n_seen_:
            cached = (self.weights_, self.n_seen_, np.einsum("ij,ij->i", self.weights_, self.weights_))
            self._w_sq = cached  # recomputed when the weights were replaced or trained further
        d2 = X @ self.weights_.T
        d2 *= -2.0  # = -(2 X) W^T: scaling by a power of two is exact
        d2 += np.einsum("ij,ij->i", X, X)[:, None]
        d2 += cached[2][None, :]
        np.maximum(d2, 0.0, out=d2)
        return np.sqrt(d2, out=d2)

    def transform(self, X: np.ndarray) -> np.ndarray:
        """Eq. (5): neuron outputs y = 1 / (1 + d), (n_samples, n_neurons)."""
        return outputs(self.distances(X))

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Index of the winning neuron of each sample."""
        return np.argmin(self.distances(X), axis=1)

    def quantization_error(self, X: np.ndarray, distances: np.ndarray | None = None) -> float:
        """Mean distance of samples to their winning neuron (`distances`: distances(X), if already computed)."""
        distances = self.distances(X) if distances is None else distances
        return float(np.mean(np.min(distances, axis=1)))

    def topographic_error(self, X: np.ndarray, distances: np.ndarray | None = None) -> float:
        """Fraction of samples whose best and second-best neurons are not neighbours on the grid
        (8-neighbourhood); `distances`: distances(X), if already computed."""
        distances = self.distances(X) if distances is None else distances
        best_two = np.argpartition(distances, 1, axis=1)[:, :2]  # [:, 0] the best, [:, 1] the second
        a, b = self.grid_[best_two[:, 0]], self.grid_[best_two[:, 1]]
        return float(np.mean(np.max(np.abs(a - b), axis=1) > 1.0))


def outputs(distances: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Eq. (5) from eq. (3)'s distances: y = 1 / (1 + d) (into `out`, which may be `distances` itself)."""
    y = np.add(distances, 1.0, out=out)
    return np.divide(1.0, y, out=y)
