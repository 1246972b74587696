"""Fuzzy building blocks, vectorised over the task-space axes.

- ``zmf``/``smf``: the quadratic Z- and S-shaped membership functions of eq. (49)-(50),
  ``zmf + smf = 1`` everywhere;
- ``gaussian``: eq. (57), mu(x) = exp(-((x - gamma) / zeta)^2);
- ``normalized_basis``: eq. (60), Psi_i(s) = mu_i(s) / sum_j mu_j(s), one SISO rule base per axis;
- ``RuleBase``: centres and widths of the linguistic terms NB ... PB.

Shapes: an input ``s`` of shape (n,) (one value per axis); centres and widths of shape (n, M)
(M rules per axis); outputs of shape (n, M).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afsmc.control.spec import RulesSpec

__all__ = [
    "TERMS_5",
    "TERMS_7",
    "RuleBase",
    "gaussian",
    "normalized_basis",
    "smf",
    "term_names",
    "zmf",
]

TERMS_7 = ("NB", "NM", "NS", "ZE", "PS", "PM", "PB")
TERMS_5 = ("NB", "NS", "ZE", "PS", "PB")


def term_names(count: int) -> tuple[str, ...]:
    """The linguistic terms of a rule base of ``count`` rules: NB ... PB for 5 and 7, else R0 ..."""
    return {5: TERMS_5, 7: TERMS_7}.get(count, tuple(f"R{i}" for i in range(count)))


def zmf(s: np.ndarray, half_width: float = 0.5) -> np.ndarray:
    """Eq. (49), A_1^1: 1 for s <= -a, 0 for s >= a, quadratic in between (a = half_width)."""
    u = np.asarray(s, dtype=float) / (2.0 * half_width) + 0.5
    u = np.minimum(np.maximum(u, 0.0), 1.0)  # clipped to 0 .. 1 (np.clip costs 3x more)
    return np.where(u <= 0.5, 1.0 - 2.0 * u * u, 2.0 * (u - 1.0) * (u - 1.0))


def smf(s: np.ndarray, half_width: float = 0.5) -> np.ndarray:
    """Eq. (50), A_1^2 = 1 - A_1^1: 0 for s <= -a, 1 for s >= a."""
    return 1.0 - zmf(s, half_width)


def gaussian(x: np.ndarray, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Eq. (57): exp(-((x - gamma)/zeta)^2). x (n,), centres/widths (n, M) -> (n, M)."""
    z = (np.asarray(x, dtype=float)[:, None] - centres) / widths
    return np.exp(-z * z)


def normalized_basis(s: np.ndarray, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Eq. (60): Psi(s) = mu(s) / sum mu(s), per axis; rows sum to 1. Shapes as ``gaussian``.

    Far outside the rule base every Gaussian underflows; the outermost rule then takes the
    whole weight (the limit of the normalised basis), so Psi never becomes NaN.
    """
    mu = gaussian(s, centres, widths)
    total = mu.sum(axis=1, keepdims=True)
    if total.min() > 1e-300:
        return mu / total
    out = np.empty_like(mu)
    for i in range(mu.shape[0]):
        if total[i, 0] > 1e-300:
            out[i] = mu[i] / total[i, 0]
        else:
            out[i] = 0.0
            out[i, np.argmin(np.abs(s[i] - centres[i]))] = 1.0
    return out


@dataclass(frozen=True)
class RuleBase:
    """SISO rule base of M Gaussian terms per axis: ``centres``, ``widths`` of shape (n, M)."""

    centres: np.ndarray
    widths: np.ndarray
    terms: tuple[str, ...]

    @classmethod
    def uniform(cls, n_axes: int, terms: tuple[str, ...], half_range: float) -> RuleBase:
        """Evenly spaced centres on [-half_range, half_range]; width = spacing (neighbours meet
        at exp(-1/4) = 0.78 of full membership, so the basis is smooth and has no gaps)."""
        m = len(terms)
        c = np.linspace(-half_range, half_range, m)
        w = np.full(m, 2.0 * half_range / (m - 1))
        return cls(np.tile(c, (n_axes, 1)), np.tile(w, (n_axes, 1)), terms)

    @classmethod
    def of(cls, centres, widths, terms: tuple[str, ...] | None = None, *,
           n_axes: int = 2) -> RuleBase:
        """From per-axis or shared centres and widths (lists); validates shapes and signs."""
        c = np.atleast_2d(np.asarray(centres, dtype=float))
        w = np.atleast_2d(np.asarray(widths, dtype=float))
        if c.shape[0] == 1:
            c = np.tile(c, (n_axes, 1))
        if w.shape[0] == 1:
            w = np.tile(w, (c.shape[0], 1))
        if w.shape[1] == 1:
            w = np.tile(w, (1, c.shape[1]))
        if c.shape != w.shape:
            raise ValueError("centres and widths must have the same number of rules")
        if c.shape[0] != n_axes:
            raise ValueError(f"centres: give one row or {n_axes} (one per task axis)")
        if np.any(w <= 0):
            raise ValueError("widths must be > 0")
        return cls(c, w, terms or term_names(c.shape[1]))

    @classmethod
    def from_spec(cls, spec: RulesSpec, n_axes: int = 2) -> RuleBase:
        """From a scenario's ``rules`` section, one rule base per task axis: explicit centres
        (widths default to the smallest spacing), or ``count`` terms evenly spaced on
        [-half_range, half_range]."""
        if spec.centres is None:
            return cls.uniform(n_axes, term_names(spec.count), spec.half_range)
        widths = spec.widths if spec.widths is not None else [
            float(np.min(np.diff(sorted(spec.centres))))]
        try:
            return cls.of(spec.centres, widths, n_axes=n_axes)
        except ValueError as exc:
            raise ValueError(f"rules: {exc}") from None

    @property
    def size(self) -> int:
        return self.centres.shape[1]

    def basis(self, s: np.ndarray) -> np.ndarray:
        """Psi(s), shape (n, M)."""
        return normalized_basis(s, self.centres, self.widths)
