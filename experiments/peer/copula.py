"""The Gaussian copula with quantile-map marginals (copula_proposal.cc),
one per lane-cycle, and its parameters gathered per chain."""
import math

import numpy as np

from .defaults import INFLATION, KNOTS, OUTER, TAIL_SLOPE, WIDE_FACTOR, \
    WIDE_SHARE
from scipy import special


def cholesky3(a):
    """Lower Cholesky factors of a stack of 3x3 matrices; NaN where one is
    not positive definite (np.linalg.cholesky raises for the whole stack)."""
    L = np.zeros_like(a)
    L[:, 0, 0] = np.sqrt(a[:, 0, 0])
    L[:, 1, 0] = a[:, 1, 0] / L[:, 0, 0]
    L[:, 2, 0] = a[:, 2, 0] / L[:, 0, 0]
    L[:, 1, 1] = np.sqrt(a[:, 1, 1] - L[:, 1, 0] ** 2)
    L[:, 2, 1] = (a[:, 2, 1] - L[:, 2, 0] * L[:, 1, 0]) / L[:, 1, 1]
    L[:, 2, 2] = np.sqrt(a[:, 2, 2] - L[:, 2, 0] ** 2 - L[:, 2, 1] ** 2)
    return L


def inverse_lower3(L):
    inv = np.zeros_like(L)
    inv[:, 0, 0] = 1.0 / L[:, 0, 0]
    inv[:, 1, 1] = 1.0 / L[:, 1, 1]
    inv[:, 2, 2] = 1.0 / L[:, 2, 2]
    inv[:, 1, 0] = -L[:, 1, 0] * inv[:, 0, 0] * inv[:, 1, 1]
    inv[:, 2, 1] = -L[:, 2, 1] * inv[:, 1, 1] * inv[:, 2, 2]
    inv[:, 2, 0] = -(L[:, 2, 0] * inv[:, 0, 0] + L[:, 2, 1] * inv[:, 1, 0]) * \
        inv[:, 2, 2]
    return inv


def matvec(m, z):
    return np.einsum("kij,kj->ki", m, z)


class Copula:
    """The Gaussian copula with quantile-map marginals (copula_proposal.cc),
    one per lane-cycle, fitted to pools (lane-cycles, draws, 3)."""

    def __init__(self, pool, lower, upper):
        m = pool.shape[1]
        n = len(pool)
        self.z0, self.dz = -OUTER, 2.0 * OUTER / (KNOTS - 1)
        zk = self.z0 + self.dz * np.arange(KNOTS)
        p = special.ndtr(zk)
        h = (m - 1) * p
        lo = np.floor(h).astype(int)
        hi = np.minimum(lo + 1, m - 1)
        frac = h - lo
        self.ok = np.ones(n, bool)
        self.lower, self.upper = lower, upper
        self.x = np.empty((n, 3, KNOTS))
        v = np.sort(pool, axis=1)
        for d in range(3):
            vd = v[:, :, d]
            rng_ = vd[:, -1] - vd[:, 0]
            width = upper[:, d] - lower[:, d]
            self.ok &= rng_ > 1e-9 * width
            min_gap = 1e-3 * rng_ / KNOTS
            margin = 1e-6 * width
            qx = vd[:, lo] + frac * (vd[:, hi] - vd[:, lo])
            xs = self.x[:, d]
            xs[:, 0] = np.maximum(qx[:, 0], lower[:, d] + margin)
            for k in range(1, KNOTS):
                xs[:, k] = np.maximum(qx[:, k], xs[:, k - 1] + min_gap)
            squeezed = xs[:, -1] > upper[:, d] - margin
            if squeezed.any():
                xs[squeezed, -1] = upper[squeezed, d] - margin[squeezed]
                for k in range(KNOTS - 2, -1, -1):
                    xs[squeezed, k] = np.minimum(
                        xs[squeezed, k], xs[squeezed, k + 1] - min_gap[squeezed])
                self.ok &= ~(squeezed & (xs[:, 0] <= lower[:, d]))
        gaps = np.diff(self.x, axis=2)
        self.log_slope = np.log(self.dz / gaps)
        self.slope_low = TAIL_SLOPE * gaps[:, :, 0] / self.dz
        self.slope_high = TAIL_SLOPE * gaps[:, :, -1] / self.dz
        self.gap_low = self.x[:, :, 0] - lower
        self.gap_high = upper - self.x[:, :, -1]
        self.log_gap_low = np.log(self.gap_low)
        self.log_gap_high = np.log(self.gap_high)
        self.rate_low = self.gap_low / self.slope_low
        self.rate_high = self.gap_high / self.slope_high
        self.log_rate_low = np.log(self.rate_low)
        self.log_rate_high = np.log(self.rate_high)
        # Dependence: the correlation of the draws' normal scores.
        bound = self.bind(np.repeat(np.arange(n), m))
        z, _ = bound.score(bound.inside(pool.reshape(-1, 3)))
        z = z.reshape(n, m, 3)
        zc = z - z.mean(axis=1, keepdims=True)
        cov = np.einsum("nmi,nmj->nij", zc, zc) / (m - 1)
        sd = np.sqrt(np.einsum("nii->ni", cov))
        corr = cov / (sd[:, :, None] * sd[:, None, :])
        corr[:, np.arange(3), np.arange(3)] = 1.0
        corr = 0.98 * corr + 0.02 * np.eye(3)
        self.chol, self.chol_inv, self.log_norm = [], [], []
        for c, share in ((INFLATION, 1.0 - WIDE_SHARE),
                         (INFLATION * WIDE_FACTOR, WIDE_SHARE)):
            L = cholesky3(c * c * corr)
            good = np.isfinite(L).all(axis=(1, 2)) & np.isfinite(corr).all(
                axis=(1, 2))
            self.ok &= good
            L = np.where(good[:, None, None], L, np.eye(3))
            self.chol.append(L)
            self.chol_inv.append(inverse_lower3(L))
            self.log_norm.append(math.log(share) - 1.5 * math.log(2 * math.pi) -
                                 np.log(np.einsum("nii->ni", L)).sum(axis=1))

    def bind(self, c):
        """The proposal's parameters gathered for rows of lane-cycles c."""
        return BoundCopula(self, c)


class BoundCopula:
    """A Copula's parameters per row, gathered once for a round's rows."""

    # Per-coordinate parameters, gathered per row.
    PARAMETERS = ("lower", "upper", "gap_low", "gap_high", "slope_low",
                  "slope_high", "log_gap_low", "log_gap_high", "rate_low",
                  "rate_high", "log_rate_low", "log_rate_high")

    def __init__(self, q, c):
        self.z0, self.dz = q.z0, q.dz
        self.z_top = q.z0 + (KNOTS - 1) * q.dz
        for name in self.PARAMETERS:
            setattr(self, name, getattr(q, name)[c])
        self.knots = q.x[c]  # (rows, 3, KNOTS)
        self.flat_knots = self.knots.reshape(-1)
        self.flat_slopes = q.log_slope[c].reshape(-1)
        k = len(c)
        self.base = np.arange(k * 3).reshape(k, 3)
        self.margin = 1e-12 * (self.upper - self.lower)
        if hasattr(q, "chol"):
            self.chol = [L[c] for L in q.chol]
            self.chol_inv = [L[c] for L in q.chol_inv]
            self.log_norm = [a[c] for a in q.log_norm]

    def inside(self, x):
        return np.clip(x, self.lower + self.margin, self.upper - self.margin)

    def value(self, z):
        """x and log dz/dx of scores z (rows, 3)."""
        u = (z - self.z0) / self.dz
        seg = np.clip(u.astype(np.intp), 0, KNOTS - 2)
        at = self.base * KNOTS + seg
        x0, x1 = self.flat_knots[at], self.flat_knots[at + 1]
        inner = x0 + (u - seg) * (x1 - x0)
        gl, gh = self.gap_low, self.gap_high
        low = self.lower + gl * np.exp((z - self.z0) * self.slope_low / gl)
        high = self.upper - gh * np.exp(-(u - (KNOTS - 1)) * self.dz *
                                        self.slope_high / gh)
        below, above = u <= 0, u >= KNOTS - 1
        x = np.where(below, low, np.where(above, high, inner))
        ls = np.where(
            below,
            self.log_rate_low - self.log_gap_low - (z - self.z0) / self.rate_low,
            np.where(above,
                     self.log_rate_high - self.log_gap_high +
                     (z - self.z_top) / self.rate_high,
                     self.flat_slopes[self.base * (KNOTS - 1) + seg]))
        return x, ls

    def score(self, x):
        k = (x[:, :, None] >= self.knots[:, :, 1:KNOTS - 1]).sum(axis=2)
        at = self.base * KNOTS + k
        x0, x1 = self.flat_knots[at], self.flat_knots[at + 1]
        z_inner = self.z0 + (k + (x - x0) / (x1 - x0)) * self.dz
        lg_low = np.log(x - self.lower)
        lg_high = np.log(self.upper - x)
        below = x <= self.knots[:, :, 0]
        above = x >= self.knots[:, :, -1]
        z = np.where(below, self.z0 + self.rate_low *
                     (lg_low - self.log_gap_low),
                     np.where(above, self.z_top - self.rate_high *
                              (lg_high - self.log_gap_high), z_inner))
        ls = np.where(below, self.log_rate_low - lg_low,
                      np.where(above, self.log_rate_high - lg_high,
                               self.flat_slopes[self.base * (KNOTS - 1) + k]))
        return z, ls

    def log_score_density(self, z, rows=slice(None)):
        a = [self.log_norm[i][rows] - 0.5 * (matvec(
            self.chol_inv[i][rows], z) ** 2).sum(axis=1) for i in range(2)]
        return np.logaddexp(a[0], a[1])

    def log_density(self, x):
        ok = ((x > self.lower) & (x < self.upper)).all(axis=1)
        z, ls = self.score(x)
        out = self.log_score_density(z) + ls.sum(axis=1)
        return np.where(ok, out, -np.inf)

    def log_density_rows(self, rows, x):
        """log q of x at a subset of the rows."""
        sub = BoundSubset(self, rows)
        return sub.log_density(x)

    def draw(self, rng):
        k = len(self.lower)
        wide = rng.random(k) < WIDE_SHARE
        chol = np.where(wide[:, None, None], self.chol[1], self.chol[0])
        z = matvec(chol, rng.standard_normal((k, 3)))
        v, ls = self.value(z)
        x = self.inside(v)
        lq = self.log_score_density(z) + ls.sum(axis=1)
        clamped = np.flatnonzero((x != v).any(axis=1))
        if len(clamped):
            lq[clamped] = self.log_density_rows(clamped, x[clamped])
        return x, lq


class BoundSubset(BoundCopula):
    """Some rows of a BoundCopula."""

    def __init__(self, b, rows):  # noqa: super not called: a view
        self.z0, self.dz, self.z_top = b.z0, b.dz, b.z_top
        for name in self.PARAMETERS + ("knots", "margin"):
            setattr(self, name, getattr(b, name)[rows])
        self.flat_knots = self.knots.reshape(-1)
        self.flat_slopes = b.flat_slopes.reshape(len(b.lower), 3, -1)[
            rows].reshape(-1)
        self.base = np.arange(len(rows) * 3).reshape(len(rows), 3)
        self.chol = [L[rows] for L in b.chol]
        self.chol_inv = [L[rows] for L in b.chol_inv]
        self.log_norm = [a[rows] for a in b.log_norm]
