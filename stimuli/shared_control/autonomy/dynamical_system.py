"""A stable dynamical-system policy x_dot = f_g(x) learned from demonstrations (Sec. 7.2.7).

Chapter 7 learns each goal's policy (eq. 7.8, q_dot <- f_g(q)) with SEDS, the Stable Estimator
of Dynamical Systems (Khansari-Zadeh & Billard 2011, [94]). SEDS models f_g as a Gaussian
mixture regression whose components are linear systems with the attractor x* as their common
equilibrium,

    f(x) = sum_k h_k(x) A_k (x - x*),   h_k(x) = pi_k N(x; m_k, S_k) / sum_j pi_j N(x; m_j, S_j)

and guarantees global asymptotic stability at x* by the constraints A_k + A_k^T negative
definite: with V(x) = ||x - x*||^2, dV/dt = sum_k h_k(x) (x - x*)^T (A_k + A_k^T) (x - x*) < 0
for every x != x* (h_k >= 0, sum_k h_k = 1). SEDS fits all parameters jointly by a constrained
nonlinear optimisation. This module keeps SEDS's model and its stability constraints but
estimates it in convex steps instead ("a stable-by-construction estimator"):

1. With ``align_ends`` (the default) each demonstration is translated so that it ends at x*
   (default: the mean of the demonstrations' end points), as SEDS's preprocessing does; turn
   it off for demonstrations that stop short of a known x*. Velocities are central
   differences (``numpy.gradient``) unless given.
2. The gating h_k: a Gaussian mixture over the demonstrated positions, k-means++ (seeded
   ``numpy.random.Generator``) then EM, covariances regularised by ``covariance_reg`` times
   the data's mean variance.
3. The A_k: per-component weighted least squares (the GMR-style local fit, ridge
   ``ridge``), each projected onto the stable set {A : (A + A^T) / 2 <= -margin I} by clipping
   the eigenvalues of its symmetric part at -``stability_margin`` (the Frobenius-nearest
   stable matrix: the skew part is kept). Then ``refine_iterations`` steps of accelerated
   projected gradient on the mixture's own squared velocity error, sum_n ||f(x_n) -
   x_dot_n||^2, a convex problem over the A_k for fixed gating; the best iterate is kept, so
   refining never fits worse than step 3's start.

Every A_k has a symmetric part <= -margin I, so ||x - x*|| decays at least as exp(-margin t)
from any start: stable by construction, whatever the data. The price against SEDS: the
gating is fitted to the positions alone (not jointly with the velocities), and the class of
systems is SEDS's -- those contracting in the Euclidean metric; a stable linear system whose
symmetric part is indefinite cannot be reproduced exactly. The state is any R^d: Cartesian
end-effector positions, or joint angles as in chapter 7 (q in T^6, used unwrapped near the
demonstrations); mapping joint velocities to the end-effector command (u_a = K(q_dot) after
eq. 7.8, i.e. through the arm's Jacobian) is left to the caller.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
JSON = dict[str, Any]

_LOG_2PI = math.log(2.0 * math.pi)
_BIG = 1e300


def _finite_matrix(name: str, value: npt.ArrayLike, shape: tuple[int, ...]) -> FloatArray:
    # Contiguous copies: the results then depend on the values only, not on the memory layout
    # the fit left them in (a JSON round trip reproduces every bit), and nobody else's array.
    arr = np.array(value, dtype=float, order="C")
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


class StableDS:
    """x_dot = f(x) = sum_k h_k(x) A_k (x - x*): one goal's policy f_g (eq. 7.8).

    ``attractor`` x* (d,); ``priors`` pi_k (K,); ``means`` m_k (K, d); ``covariances`` S_k
    (K, d, d), symmetric positive definite; ``matrices`` A_k (K, d, d), each with A_k + A_k^T
    negative definite (checked: ``ValueError`` naming the component otherwise). Call with a
    point (d,) or a batch (N, d); the output has the same shape and is always finite.
    """

    def __init__(
        self,
        attractor: npt.ArrayLike,
        priors: npt.ArrayLike,
        means: npt.ArrayLike,
        covariances: npt.ArrayLike,
        matrices: npt.ArrayLike,
    ) -> None:
        x_star = np.asarray(attractor, dtype=float)
        if x_star.ndim != 1 or x_star.size == 0:
            raise ValueError(f"attractor must be a vector, got shape {x_star.shape}")
        d = x_star.size
        pi = np.asarray(priors, dtype=float)
        k = pi.size
        if pi.ndim != 1 or k == 0:
            raise ValueError(f"priors must be a non-empty vector, got shape {pi.shape}")
        self.attractor = _finite_matrix("attractor", x_star, (d,))
        self.priors = _finite_matrix("priors", pi, (k,))
        if np.any(pi <= 0.0) or abs(float(pi.sum()) - 1.0) > 1e-6:
            raise ValueError("priors must be positive and sum to 1")
        self.means = _finite_matrix("means", means, (k, d))
        self.covariances = _finite_matrix("covariances", covariances, (k, d, d))
        self.matrices = _finite_matrix("matrices", matrices, (k, d, d))
        for i in range(k):
            top = float(np.linalg.eigvalsh(self.matrices[i] + self.matrices[i].T).max())
            if not top < 0.0:
                raise ValueError(
                    f"matrices[{i}] + matrices[{i}]^T must be negative definite "
                    f"(largest eigenvalue {top:g}): the system would not be stable"
                )
        if not np.allclose(self.covariances, np.swapaxes(self.covariances, 1, 2)):
            raise ValueError("covariances must be symmetric")
        try:
            chol = np.linalg.cholesky(self.covariances)
        except np.linalg.LinAlgError:
            raise ValueError("covariances must be symmetric positive definite") from None
        self._precisions: FloatArray = np.asarray(np.linalg.inv(self.covariances), dtype=float)
        logdet = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
        self._log_weights: FloatArray = np.log(self.priors) - 0.5 * (logdet + d * _LOG_2PI)
        self._stack = _Stack((self,))

    @property
    def dim(self) -> int:
        return int(self.attractor.size)

    @property
    def n_components(self) -> int:
        return int(self.priors.size)

    def responsibilities(self, x: npt.ArrayLike) -> FloatArray:
        """h_k(x): shape (K,) for a point, (N, K) for a batch; rows sum to 1."""
        pts = np.asarray(x, dtype=float)
        h = self._gate(np.atleast_2d(pts))
        result: FloatArray = h if pts.ndim == 2 else h[0]
        return result

    def _gate(self, pts: FloatArray) -> FloatArray:
        diff = pts[:, None, :] - self.means[None, :, :]
        with np.errstate(over="ignore", invalid="ignore"):
            maha = np.einsum("nkd,kde,nke->nk", diff, self._precisions, diff)
        # Far from the data the quadratic form can overflow; the gating is then arbitrary
        # but must stay a distribution (the stability argument needs only h_k >= 0, sum 1).
        maha = np.nan_to_num(maha, nan=_BIG, posinf=_BIG)
        logp = self._log_weights - 0.5 * maha
        logp -= logp.max(axis=1, keepdims=True)
        h = np.exp(logp)
        out: FloatArray = h / h.sum(axis=1, keepdims=True)
        return out

    def __call__(self, x: npt.ArrayLike) -> FloatArray:
        """x_dot = f(x) for a point (d,) or a batch (N, d); ``ValueError`` if not finite."""
        pts = _checked_points(x, self.dim)
        if pts.ndim == 1:
            out: FloatArray = _point_commands(pts, self._stack)[0]
            return out
        h = self._gate(pts)
        y = pts - self.attractor
        batch: FloatArray = np.einsum("nk,kde,ne->nd", h, self.matrices, y)
        return batch

    def to_json(self) -> JSON:
        return {
            "attractor": self.attractor.tolist(),
            "priors": self.priors.tolist(),
            "means": self.means.tolist(),
            "covariances": self.covariances.tolist(),
            "matrices": self.matrices.tolist(),
        }

    @classmethod
    def from_json(cls, data: JSON) -> StableDS:
        """The inverse of ``to_json``; re-checks stability (tampered or corrupt data raise)."""
        return cls(
            data["attractor"], data["priors"], data["means"], data["covariances"], data["matrices"]
        )


class GoalPolicies:
    """The policies f_g of all goals, evaluated together: u_a,g = f_g(x) for every g (eq. 7.1
    for all g at once), shape (n_g, d). One vectorised pass over all goals' components, so
    10 goals cost little more than one."""

    def __init__(self, models: Sequence[StableDS]) -> None:
        self.models = tuple(models)
        if not self.models:
            raise ValueError("models must hold at least one StableDS")
        dims = {m.dim for m in self.models}
        if len(dims) != 1:
            raise ValueError(f"every model must have the same dimension, got {sorted(dims)}")
        self._stack = _Stack(self.models)

    def __len__(self) -> int:
        return len(self.models)

    def __call__(self, x: npt.ArrayLike) -> FloatArray:
        pts = _checked_points(x, self.models[0].dim)
        if pts.ndim != 1:
            raise ValueError(f"x must be one point ({self.models[0].dim},), got {pts.shape}")
        return _point_commands(pts, self._stack)

    def to_json(self) -> JSON:
        return {"models": [m.to_json() for m in self.models]}

    @classmethod
    def from_json(cls, data: JSON) -> GoalPolicies:
        return cls([StableDS.from_json(m) for m in data["models"]])


class _Stack:
    """All components of several models side by side (goal g owns a contiguous segment)."""

    def __init__(self, models: Sequence[StableDS]) -> None:
        counts = np.array([m.n_components for m in models])
        self.starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
        self.owner = np.repeat(np.arange(len(models)), counts)
        self.means = np.concatenate([m.means for m in models])
        self.precisions = np.concatenate([m._precisions for m in models])
        self.log_weights = np.concatenate([m._log_weights for m in models])
        self.matrices = np.concatenate([m.matrices for m in models])
        self.attractors = np.concatenate(
            [m.attractor[None].repeat(m.n_components, 0) for m in models]
        )


def _checked_points(x: npt.ArrayLike, dim: int) -> FloatArray:
    pts = np.asarray(x, dtype=float)
    if pts.shape[-1:] != (dim,) or pts.ndim > 2:
        raise ValueError(f"x must be ({dim},) or (N, {dim}), got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError("x must be finite")
    return pts


def _point_commands(x: FloatArray, stack: _Stack) -> FloatArray:
    """f_g(x) for every model of ``stack`` at one point: shape (n_models, d)."""
    diff = x - stack.means
    with np.errstate(over="ignore", invalid="ignore"):
        maha = np.einsum("kd,kd->k", np.matmul(stack.precisions, diff[:, :, None])[:, :, 0], diff)
        rates = np.matmul(stack.matrices, (x - stack.attractors)[:, :, None])[:, :, 0]
    # Far from the data the quadratic form can overflow (inf, or inf - inf = NaN); the gating
    # is then arbitrary but must stay a distribution (stability needs only h_k >= 0, sum 1).
    logp = stack.log_weights - 0.5 * np.fmin(maha, _BIG)
    top = np.maximum.reduceat(logp, stack.starts)
    weights = np.exp(logp - top[stack.owner])
    h = weights / np.add.reduceat(weights, stack.starts)[stack.owner]
    out: FloatArray = np.add.reduceat(h[:, None] * rates, stack.starts, axis=0)
    return out


def project_stable(matrix: FloatArray, margin: float) -> FloatArray:
    """The Frobenius-nearest A' to ``matrix`` (one (d, d) or a stack (K, d, d)) with
    (A' + A'^T) / 2 <= -margin I: the symmetric part's eigenvalues clipped at -margin, the
    skew-symmetric part kept."""
    sym = 0.5 * (matrix + np.swapaxes(matrix, -1, -2))
    skew = matrix - sym
    values, vectors = np.linalg.eigh(sym)
    clipped = np.minimum(values, -margin)
    out: FloatArray = (vectors * clipped[..., None, :]) @ np.swapaxes(vectors, -1, -2) + skew
    return out


@dataclass(frozen=True, slots=True)
class StableDSEstimator:
    """Fits a ``StableDS`` to demonstrations; see the module docstring for the steps.

    ``n_components`` K (default 3; fewer if the data are too few); ``kmeans_iterations``
    (default 20) and ``em_iterations`` (default 50, stopping early below ``em_tolerance``
    1e-6 per point) for the gating; ``covariance_reg`` (default 1e-3, relative to the mean
    variance of the positions); ``ridge`` (default 1e-6, relative) for the least squares;
    ``stability_margin`` (default 0.05, in 1/s for x_dot in units/s): the guaranteed
    exponential rate; ``refine_iterations`` (default 200, 0 skips refining); ``seed``
    (default 0) for k-means++; ``align_ends`` (default True): translate each demonstration
    to end at x*.
    """

    n_components: int = 3
    kmeans_iterations: int = 20
    em_iterations: int = 50
    em_tolerance: float = 1e-6
    covariance_reg: float = 1e-3
    ridge: float = 1e-6
    stability_margin: float = 0.05
    refine_iterations: int = 200
    seed: int = 0
    align_ends: bool = True

    def __post_init__(self) -> None:
        for name in ("n_components",):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)!r}")
        for name in ("kmeans_iterations", "em_iterations", "refine_iterations", "seed"):
            if int(getattr(self, name)) < 0:
                raise ValueError(f"{name} must not be negative, got {getattr(self, name)!r}")
        for name in ("covariance_reg", "stability_margin"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        for name in ("em_tolerance", "ridge"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a non-negative number, got {value!r}")

    def fit(
        self,
        demos: Sequence[npt.ArrayLike],
        dt: float | Sequence[float] = 0.01,
        velocities: Sequence[npt.ArrayLike] | None = None,
        attractor: npt.ArrayLike | None = None,
    ) -> StableDS:
        """A ``StableDS`` from demonstrations ``demos`` (each (T_i, d), T_i >= 2, sampled
        every ``dt`` seconds: one value or one per demo), optionally with their
        ``velocities`` (same shapes) and the ``attractor`` x* (default: mean end point)."""
        xs, xdots, x_star = self._data(demos, dt, velocities, attractor)
        rng = np.random.default_rng(self.seed)
        k = max(1, min(self.n_components, xs.shape[0] // (xs.shape[1] + 1)))
        priors, means, covs = self._gmm(xs, k, rng)
        # The gating of the final model, before its A_k are known (any stable stand-in will do).
        gating = StableDS(x_star, priors, means, covs, -np.eye(xs.shape[1])[None].repeat(k, 0))
        h = gating.responsibilities(xs)
        y = xs - x_star
        matrices = self._local_fit(y, xdots, h)
        if self.refine_iterations:
            matrices = self._refine(y, xdots, h, matrices)
        return StableDS(x_star, priors, means, covs, matrices)

    def _data(
        self,
        demos: Sequence[npt.ArrayLike],
        dt: float | Sequence[float],
        velocities: Sequence[npt.ArrayLike] | None,
        attractor: npt.ArrayLike | None,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        trajectories = [np.asarray(d, dtype=float) for d in demos]
        if not trajectories:
            raise ValueError("demos must hold at least one demonstration")
        dim = trajectories[0].shape[-1] if trajectories[0].ndim == 2 else 0
        for i, traj in enumerate(trajectories):
            if traj.ndim != 2 or traj.shape[1] != dim or dim == 0 or traj.shape[0] < 2:
                raise ValueError(f"demos[{i}] must be (T >= 2, d = {dim}), got shape {traj.shape}")
            if not np.all(np.isfinite(traj)):
                raise ValueError(f"demos[{i}] must be finite")
        if isinstance(dt, int | float):
            steps = [float(dt)] * len(trajectories)
        else:
            steps = [float(s) for s in dt]
        if len(steps) != len(trajectories) or not all(math.isfinite(s) and s > 0 for s in steps):
            raise ValueError("dt must be positive: one value or one per demonstration")
        x_star = (
            np.mean([t[-1] for t in trajectories], axis=0)
            if attractor is None
            else _finite_matrix("attractor", attractor, (dim,))
        )
        if velocities is None:
            rates = [np.gradient(t, s, axis=0) for t, s in zip(trajectories, steps, strict=True)]
        else:
            if len(velocities) != len(trajectories):
                raise ValueError("velocities must hold one array per demonstration")
            rates = [
                _finite_matrix(f"velocities[{i}]", v, t.shape)
                for i, (v, t) in enumerate(zip(velocities, trajectories, strict=True))
            ]
        if self.align_ends:
            trajectories = [t - t[-1] + x_star for t in trajectories]
        return np.concatenate(trajectories), np.concatenate(rates), x_star

    def _gmm(
        self, xs: FloatArray, k: int, rng: np.random.Generator
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        n, d = xs.shape
        reg = self.covariance_reg * max(float(xs.var(axis=0).mean()), 1e-12) * np.eye(d)
        means = _kmeans(xs, k, self.kmeans_iterations, rng)
        labels = np.argmin(((xs[:, None, :] - means[None]) ** 2).sum(-1), axis=1)
        resp = np.eye(k)[labels]
        previous = -np.inf
        for iteration in range(self.em_iterations + 1):
            weight = resp.sum(axis=0) + 1e-12
            priors = weight / n
            means = (resp.T @ xs) / weight[:, None]
            diff = xs[:, None, :] - means[None]
            covs = np.einsum("nk,nkd,nke->kde", resp, diff, diff) / weight[:, None, None] + reg
            if iteration == self.em_iterations:
                break
            chol = np.linalg.cholesky(covs)
            solved = np.linalg.solve(chol[None], diff[..., None])[..., 0]
            logdet = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
            logp = np.log(priors) - 0.5 * ((solved**2).sum(-1) + logdet + d * _LOG_2PI)
            top = logp.max(axis=1, keepdims=True)
            norm = top[:, 0] + np.log(np.exp(logp - top).sum(axis=1))
            resp = np.exp(logp - norm[:, None])
            loglik = float(norm.mean())
            if loglik - previous < self.em_tolerance:
                break
            previous = loglik
        return priors, means, covs

    def _local_fit(self, y: FloatArray, ydot: FloatArray, h: FloatArray) -> FloatArray:
        d = y.shape[1]
        gram = np.einsum("nk,nd,ne->kde", h, y, y)
        cross = np.einsum("nk,nd,ne->kde", h, ydot, y)
        scale = np.trace(gram, axis1=1, axis2=2) / d + 1e-12
        gram += (self.ridge * scale + 1e-12)[:, None, None] * np.eye(d)
        # A_k = cross_k gram_k^-1 (gram symmetric): solve gram A^T = cross^T.
        local = np.swapaxes(np.linalg.solve(gram, np.swapaxes(cross, 1, 2)), 1, 2)
        return project_stable(local, self.stability_margin)

    def _refine(
        self, y: FloatArray, ydot: FloatArray, h: FloatArray, start: FloatArray
    ) -> FloatArray:
        """Accelerated projected gradient (FISTA) on 1/2 sum_n ||sum_k h_nk A_k y_n -
        ydot_n||^2 over the stable set; returns the best iterate."""
        k, d, _ = start.shape
        z = (h[:, :, None] * y[:, None, :]).reshape(len(y), k * d)  # row n: kron(h_n, y_n)
        gram = z.T @ z
        cross = ydot.T @ z  # (d, K d)
        lipschitz = float(np.linalg.eigvalsh(gram).max()) + 1e-12

        def flat(a: FloatArray) -> FloatArray:
            out: FloatArray = np.swapaxes(a, 0, 1).reshape(d, k * d)  # W = [A_1 ... A_K]
            return out

        def unflat(w: FloatArray) -> FloatArray:
            out: FloatArray = np.swapaxes(w.reshape(d, k, d), 0, 1)
            return out

        def loss(w: FloatArray) -> float:
            return float(0.5 * np.einsum("ij,jk,ik->", w, gram, w) - np.einsum("ij,ij->", w, cross))

        best = current = flat(start)
        best_loss = loss(best)
        momentum, t = current, 1.0
        for _ in range(self.refine_iterations):
            step = momentum - (momentum @ gram - cross) / lipschitz
            nxt = flat(project_stable(unflat(step), self.stability_margin))
            t_next = 0.5 * (1.0 + math.sqrt(1.0 + 4.0 * t * t))
            momentum = nxt + ((t - 1.0) / t_next) * (nxt - current)
            current, t = nxt, t_next
            value = loss(current)
            if value < best_loss:
                best, best_loss = current, value
        return unflat(best)

    def to_json(self) -> JSON:
        return {
            "n_components": self.n_components,
            "kmeans_iterations": self.kmeans_iterations,
            "em_iterations": self.em_iterations,
            "em_tolerance": self.em_tolerance,
            "covariance_reg": self.covariance_reg,
            "ridge": self.ridge,
            "stability_margin": self.stability_margin,
            "refine_iterations": self.refine_iterations,
            "seed": self.seed,
            "align_ends": self.align_ends,
        }

    @classmethod
    def from_json(cls, data: JSON) -> StableDSEstimator:
        """The inverse of ``to_json``; missing keys take the defaults."""
        default = cls()
        ints = ("n_components", "kmeans_iterations", "em_iterations", "refine_iterations", "seed")
        floats = ("em_tolerance", "covariance_reg", "ridge", "stability_margin")
        values: dict[str, Any] = {key: int(data.get(key, getattr(default, key))) for key in ints}
        values.update({key: float(data.get(key, getattr(default, key))) for key in floats})
        values["align_ends"] = bool(data.get("align_ends", default.align_ends))
        return cls(**values)


def _kmeans(xs: FloatArray, k: int, iterations: int, rng: np.random.Generator) -> FloatArray:
    """k-means++ seeding (from ``rng``) then Lloyd iterations; empty clusters keep their centre."""
    n = xs.shape[0]
    centres = [xs[int(rng.integers(n))]]
    for _ in range(1, k):
        dist = ((xs[:, None, :] - np.array(centres)[None]) ** 2).sum(-1).min(axis=1)
        total = float(dist.sum())
        index = int(rng.choice(n, p=dist / total)) if total > 0 else int(rng.integers(n))
        centres.append(xs[index])
    means = np.array(centres)
    for _ in range(iterations):
        labels = np.argmin(((xs[:, None, :] - means[None]) ** 2).sum(-1), axis=1)
        updated = means.copy()
        for j in range(k):
            members = xs[labels == j]
            if len(members):
                updated[j] = members.mean(axis=0)
        if np.allclose(updated, means):
            break
        means = updated
    return means
