"""The chains: the Laplace round (RunLaplaceChain) and the copula rounds
(copula_sampler.cc), every chain of every lane-cycle a row."""
import numpy as np
from scipy import special

from .copula import Copula, cholesky3, inverse_lower3, matvec
from .defaults import CHAINS, GLOBAL, LAPLACE_BURN, LAPLACE_INDEPENDENCE, \
    LAPLACE_INFLATION, PER_ROUND, WALK_SCALE, WARM_GLOBAL, WARM_INDEPENDENCE


def reflect(y, lo, hi):
    """y folded into [lo, hi] by repeated reflection (mh_sampler.cc)."""
    w = hi - lo
    z = np.fmod(y - lo, 2.0 * w)
    z = np.where(z < 0, z + 2.0 * w, z)
    out = lo + np.where(z <= w, z, 2.0 * w - z)
    return np.where((y >= lo) & (y <= hi), y, out)


class Laplace:
    """The Laplace chain's proposal (RunLaplaceChain), per row."""

    def __init__(self, rows, mean, cov):
        width = rows.upper - rows.lower
        cov = LAPLACE_INFLATION ** 2 * cov + \
            1e-6 * width[:, :, None] ** 2 * np.eye(3)
        chol = cholesky3(cov)
        bad = ~np.isfinite(chol).all(axis=(1, 2))
        if bad.any():
            chol[bad] = cholesky3(
                (0.1 * width[bad])[:, :, None] ** 2 * np.eye(3))
            cov[bad] = (0.1 * width[bad])[:, :, None] ** 2 * np.eye(3)
        self.mean, self.chol = mean, chol
        self.chol_inv = inverse_lower3(chol)
        self.walk = WALK_SCALE * chol / LAPLACE_INFLATION
        sd = np.sqrt(np.einsum("kii->ki", cov))
        self.fold = np.where(mean - rows.lower < 3 * sd, -1,
                             np.where(rows.upper - mean < 3 * sd, 1, 0))
        self.edge = np.where(self.fold < 0, rows.lower, rows.upper)

    def draw(self, rng):
        y = self.mean + matvec(self.chol, rng.standard_normal(self.mean.shape))
        out = ((self.fold < 0) & (y < self.edge)) | \
            ((self.fold > 0) & (y > self.edge))
        return np.where(out, 2 * self.edge - y, y)

    def log_q(self, p):
        terms = []
        for mask in range(8):
            flip = np.array([(mask >> d) & 1 for d in range(3)], bool)
            valid = (self.fold[:, flip] != 0).all(axis=1)
            image = np.where(flip, 2 * self.edge - p, p)
            z = matvec(self.chol_inv, image - self.mean)
            terms.append(np.where(valid, -0.5 * (z * z).sum(axis=1), -np.inf))
        return special.logsumexp(np.array(terms), axis=0)


def inside(y, rows):
    return ((y >= rows.lower) & (y <= rows.upper)).all(axis=1)


def laplace_chains(rows, rng):
    """Round 1: a Laplace chain per row; returns the kept draws (rows,
    iterations, 3) and the last state."""
    lc = rows.lc
    q = Laplace(rows, lc.laplace_mean[rows.cycles], lc.laplace_cov[rows.cycles])
    width = rows.upper - rows.lower
    k = len(rows.cycles)
    x = q.draw(rng)
    lp = np.where(inside(x, rows), rows.log_density(x), -np.inf)
    for tries in range(1, 1000):
        bad = ~np.isfinite(lp)
        if not bad.any():
            break
        y = q.draw(rng) if tries < 500 else \
            rows.lower + width * rng.random((k, 3))
        ly = np.where(inside(y, rows), rows.log_density(y), -np.inf)
        x = np.where(bad[:, None], y, x)
        lp = np.where(bad, ly, lp)
    lq = q.log_q(x)
    burn = int(PER_ROUND * LAPLACE_BURN)
    draws = np.empty((k, PER_ROUND - burn, 3))
    for i in range(PER_ROUND):
        pick = rng.random(k)
        indep = pick < LAPLACE_INDEPENDENCE
        glob = ~indep & (pick < LAPLACE_INDEPENDENCE + GLOBAL)
        walk = reflect(x + matvec(q.walk, rng.standard_normal((k, 3))),
                       rows.lower, rows.upper)
        uni = rows.lower + width * rng.random((k, 3))
        y = np.where(indep[:, None], q.draw(rng),
                     np.where(glob[:, None], uni, walk))
        ly = np.where(inside(y, rows), rows.log_density(y), -np.inf)
        ly = np.where(np.isnan(ly), -np.inf, ly)
        lq_y = q.log_q(y)
        log_alpha = ly - lp + np.where(indep, lq - lq_y, 0.0)
        accept = (log_alpha >= 0) | (np.log(rng.random(k)) < log_alpha)
        x = np.where(accept[:, None], y, x)
        lp = np.where(accept, ly, lp)
        lq = np.where(accept, lq_y, lq)  # the image's log q, whatever moved
        if i >= burn:
            draws[:, i - burn] = x
    return draws, x


def walk_factor(pool, lower, upper):
    width = upper - lower
    mean = pool.mean(axis=1, keepdims=True)
    d = pool - mean
    cov = np.einsum("nmi,nmj->nij", d, d) / (pool.shape[1] - 1)
    cov += 1e-8 * width[:, :, None] ** 2 * np.eye(3)
    L = cholesky3(cov)
    bad = ~np.isfinite(L).all(axis=(1, 2))
    if bad.any():
        L[bad] = cholesky3((0.05 * width[bad])[:, :, None] ** 2 * np.eye(3))
    return WALK_SCALE * L


def copula_round(rows, copula, walk, x, iterations, independence, glob, rng,
                 local=None):
    """`iterations` MH steps of every row from x (RunRound); returns the
    draws (rows, iterations, 3) and the last state. `local`: each row's
    lane-cycle in the copula and walk (by default CHAINS rows each, in
    order)."""
    k = len(rows.cycles)
    if local is None:
        local = np.arange(k) // CHAINS
    width = rows.upper - rows.lower
    q = copula.bind(local)
    lp = rows.log_density(x)
    lq = q.log_density(x)
    draws = np.empty((k, iterations, 3))
    for i in range(iterations):
        pick = rng.random(k)
        indep = pick < independence
        glb = ~indep & (pick < independence + glob)
        yc, lq_y = q.draw(rng)
        uni = rows.lower + width * rng.random((k, 3))
        step = reflect(x + matvec(walk[local], rng.standard_normal((k, 3))),
                       rows.lower, rows.upper)
        y = np.where(indep[:, None], yc, np.where(glb[:, None], uni, step))
        ly = rows.log_density(y)
        ly = np.where(np.isnan(ly), -np.inf, ly)
        finite = np.isfinite(ly)
        log_alpha = ly - lp + np.where(indep & finite, lq - lq_y, 0.0)
        accept = finite & ((log_alpha >= 0) |
                           (-rng.standard_exponential(k) < log_alpha))
        x = np.where(accept[:, None], y, x)
        lp = np.where(accept, ly, lp)
        lq = np.where(accept & indep, lq_y, lq)
        moved = np.flatnonzero(accept & ~indep)
        lq[moved] = q.log_density_rows(moved, y[moved])
        draws[:, i] = x
    return draws, x


def warm_copula(rows, pool, x, warm_rounds, rng):
    """The warm-up rounds of RunCopulaRounds for lane-cycles whose rows are
    `rows` (CHAINS rows per lane-cycle, in order), then the copula and walk
    the kept draws use: returns them, the state, and where no copula could
    be fitted (flagged per lane-cycle)."""
    ncyc = len(rows.cycles) // CHAINS
    failed = np.zeros(ncyc, bool)
    lower, upper = rows.lower[::CHAINS], rows.upper[::CHAINS]
    for r in range(warm_rounds + 1):
        copula = Copula(pool, lower, upper)
        failed |= ~copula.ok
        walk = walk_factor(pool, lower, upper)
        if r == warm_rounds:
            return copula, walk, x, failed
        warm, x = copula_round(rows, copula, walk, x, PER_ROUND,
                               WARM_INDEPENDENCE, WARM_GLOBAL, rng)
        warm = warm.reshape(ncyc, CHAINS * PER_ROUND, 3)
        pool = warm if r == 0 else np.concatenate([pool, warm], axis=1)

