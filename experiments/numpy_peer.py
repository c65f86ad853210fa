#!/usr/bin/python3
"""The peer of issue 19: `d2tsc infer`'s lane-cycle sampler and summaries,
written as a strong NumPy user would write them, vectorised across every
chain of every lane-cycle at once.

It reads what `d2tsc infer --dump-fit-inputs FILE` wrote (each MH fit's
counts, GP factor, prior terms, box and Laplace approximation; the forward
and backward passes that set those priors stay the C++'s) and does the work
the C++ does from there, at infer's defaults:
  - 4 chains: a Laplace round (100 iterations, the first 20 dropped), two
    copula warm-up rounds of 100, then 700 kept iterations proposing from
    the copula (80%), uniformly over the box (2%) or by a random walk;
  - the Gaussian copula with 9 quantile knots per coordinate, exponential
    tails to the box, and a wide defensive component (15%, x2);
  - the realised queue and delay of every distinct draw;
  - posterior mean, sd and 5/25/50/75/95% quantiles of 7 quantities, and
    rank-normalised split R-hat, bulk and tail ESS of 4 (Vehtari et al.
    2021, ESS by FFT autocovariance and Geyer's initial monotone sequence);
  - up to two reruns where R-hat > 1.01 or ESS < 400: a copula fitted to
    every draw so far, twice the kept draws of the attempt before.
It differs from the C++ in its random numbers (NumPy's PCG64, not
mt19937_64 and Boost's distributions), so its draws agree in distribution,
not bit for bit. `--check` compares its log density and draw quantities
with the C++'s at the dump's check points.

Lane-cycles are processed in chunks (--chunk) to bound memory; --workers
splits the chunks over processes (NumPy and BLAS themselves run one thread
each, as OPENBLAS_NUM_THREADS=1 set here makes them).

usage: numpy_peer.py DUMP [--out CSV] [--seed S] [--workers W] [--check]
"""
import os
import sys

# glibc returns large freed blocks to the kernel at once, so every big
# temporary costs page faults (a third of the run in system time); keeping
# them is what a NumPy user who measured would do (or link jemalloc).
if "MALLOC_MMAP_THRESHOLD_" not in os.environ:
    env = dict(os.environ, MALLOC_MMAP_THRESHOLD_="4294967296",
               MALLOC_TRIM_THRESHOLD_="4294967296",
               MALLOC_TOP_PAD_="268435456")
    os.execve(sys.executable, [sys.executable] + sys.argv, env)

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402
from scipy import fft as sfft  # noqa: E402
from scipy import special  # noqa: E402

# -infinity and NaN are expected values here (absent mixture components,
# points outside a support), as in the C++.
np.seterr(all="ignore")

# infer's defaults (estimation/inference/mh_sampler.h, copula_proposal_options.h,
# lane_cycle_fit.h).
CHAINS = 4
ITERATIONS = 1000
ROUNDS = 3
PER_ROUND = int(ITERATIONS * 0.3) // ROUNDS
KEPT = ITERATIONS - ROUNDS * PER_ROUND
LAPLACE_INDEPENDENCE, LAPLACE_INFLATION, LAPLACE_BURN = 0.7, 1.2, 0.2
GLOBAL = 0.1
COPULA_INDEPENDENCE, COPULA_GLOBAL, WARM_INDEPENDENCE = 0.8, 0.02, 0.9
INFLATION, TAIL_SLOPE, OUTER, KNOTS = 1.1, 1.5, 2.0, 9
WIDE_SHARE, WIDE_FACTOR = 0.15, 2.0
RETRIES, RETRY_FACTOR = 2, 2.0
RHAT_THRESHOLD, MIN_ESS = 1.01, 400.0
LOG_SQRT_2PI = 0.91893853320467274178
WALK_SCALE = 2.38 / math.sqrt(3.0)


def nan_if_none(v):
    return np.nan if v is None else v


def neg_inf_if_none(v):
    return -np.inf if v is None else v


class LaneCycles:
    """The dump's lane-cycles as arrays, padded to the longest count."""

    def __init__(self, factors, records):
        self.records = records
        n = len(records)
        self.nmax = max(len(r["t"]) for r in records)
        shape = (n, self.nmax)
        self.t, self.y, self.mask, self.dt = (np.zeros(shape) for _ in range(4))
        self.n = np.array([len(r["t"]) for r in records])
        self.fid = np.array([r["factor"] for r in records])
        g = np.array([r["geometry"] for r in records], dtype=object)
        g[:, 4] = [np.inf if v is None else v for v in g[:, 4]]
        g = g.astype(float)
        self.range_m, self.kj, self.u, self.ts, self.storage, self.halt = g.T
        c = np.array([[nan_if_none(v) for v in r["cycle"]] for r in records])
        self.red, self.green, self.prev_green, self.prev_dep = c.T
        self.cycle = self.red + self.green
        for i, r in enumerate(records):
            k = len(r["t"])
            self.t[i, :k] = r["t"]
            self.y[i, :k] = r["y"]
            self.mask[i, :k] = 1.0
            self.dt[i, :k] = np.diff(np.append(r["t"], self.cycle[i]))
        self.flow, self.flow_sd = np.array([r["flow"] for r in records]).T

        def gauss(name):
            return np.array([[neg_inf_if_none(r["prior"][name][0]),
                              r["prior"][name][1], r["prior"][name][2]]
                             for r in records]).T

        self.log_arrival = gauss("log_arrival")
        self.saturation = gauss("saturation")
        self.spike = gauss("spike")
        self.residual = gauss("residual")
        self.arrival_uniform = np.array(
            [neg_inf_if_none(r["prior"]["arrival_uniform"]) for r in records])
        self.residual_uniform = np.array(
            [neg_inf_if_none(r["prior"]["residual_uniform"]) for r in records])
        self.lower = np.array([r["box"][0] for r in records])
        self.upper = np.array([r["box"][1] for r in records])
        self.laplace_mean = np.array([r["laplace"]["mean"] for r in records])
        self.laplace_cov = np.array(
            [r["laplace"]["covariance"] for r in records]).reshape(n, 3, 3)
        self.correct = np.array([r["correct_to_counts"] for r in records])
        self.lognorm = np.array(
            [factors[f]["log_normaliser"] for f in self.fid])
        self.factors = {
            f: (np.array(v["whitening"]).reshape(v["n"], v["n"]),
                np.array(v["smoother"]).reshape(v["n"], v["n"]))
            for f, v in factors.items()}


class Rows:
    """Per-row (one chain of one lane-cycle) parameters of a set of rows,
    and the factor groups for one GEMM per group."""

    def __init__(self, lc, cycles):
        self.lc = lc
        self.cycles = cycles  # lane-cycle index of each row
        take = lambda a: a[cycles]  # noqa: E731
        col = lambda a: take(a)[:, None]  # noqa: E731
        self.t, self.y, self.mask = take(lc.t), take(lc.y), take(lc.mask)
        self.lead = col(lc.range_m / lc.u)
        self.cap = col(lc.range_m * lc.kj)
        self.ts, self.red, self.prev_green = col(lc.ts), col(lc.red), col(
            lc.prev_green)
        self.prev_dep = take(lc.prev_dep)
        self.green, self.cycle = take(lc.green), take(lc.cycle)
        self.flow, self.flow_sd = take(lc.flow), take(lc.flow_sd)
        self.log_arrival = lc.log_arrival[:, cycles]
        self.saturation = lc.saturation[:, cycles]
        self.spike = lc.spike[:, cycles]
        self.residual = lc.residual[:, cycles]
        self.arrival_uniform = take(lc.arrival_uniform)
        self.residual_uniform = take(lc.residual_uniform)
        self.lognorm = take(lc.lognorm)
        self.lower, self.upper = take(lc.lower), take(lc.upper)
        fid = take(lc.fid)
        order = np.argsort(fid, kind="stable")
        bounds = np.flatnonzero(np.diff(fid[order])) + 1
        self.groups = []
        for idx in np.split(order, bounds):
            w, _ = lc.factors[fid[idx[0]]]
            self.groups.append((idx, np.ascontiguousarray(w.T), w.shape[0]))
        # What does not depend on theta, once per row set. Sample times lie
        # in the cycle (t >= 0), so D(t) needs no branch for t < 0.
        t, red = self.t, self.red
        self.after_red = np.maximum(0.0, t - red)  # (t - T_r)^+
        tw = t - self.ts  # the starting wave's time, t - t^S
        self.tw = tw
        self.wave_before = tw < 0.0
        self.wave_prev = np.maximum(tw, -self.prev_green)
        self.wave_after_red = np.maximum(0.0, tw - red)
        self.t_lead = t + self.lead
        self.mask_y = self.mask * self.y
        self.flow_norm = self.lognorm - np.log(self.flow_sd) - LOG_SQRT_2PI
        known = np.isfinite(self.prev_dep) & (self.prev_green[:, 0] > 0)
        self.prev_mean = np.where(known, self.prev_dep / self.prev_green[:, 0],
                                  np.inf)[:, None]

    def log_density(self, x):
        """The Newell cycle density (newell_fit.cc) at x, one point per row."""
        v, s, r0 = x[:, 0:1], x[:, 1:2], x[:, 2:3]
        rate = v + (np.minimum(s, self.prev_mean) - v) * np.minimum(1.0, r0)
        d = s * self.after_red  # D(t)
        np.minimum(d, r0 + v * self.t, out=d)
        dw = s * self.wave_after_red  # D(t - t^S)
        np.minimum(dw, r0 + v * self.tw, out=dw)
        np.copyto(dw, rate * self.wave_prev, where=self.wave_before)
        dw += self.cap
        # xi = max(0, min(A(t + L/u), N_cap + D(t - t^S)) - D(t))
        count = r0 + v * self.t_lead
        np.minimum(count, dw, out=count)
        count -= d
        np.maximum(count, 0.0, out=count)
        count *= self.mask
        res = np.subtract(self.mask_y, count, out=count)
        quad = np.empty(len(x))
        for idx, wt, n in self.groups:
            w = res[idx, :n] @ wt
            quad[idx] = np.einsum("ij,ij->i", w, w)
        # D(T_c) against the split cycle flow.
        v, s, r0 = x[:, 0], x[:, 1], x[:, 2]
        vg = r0 + v * self.red[:, 0]
        clears = (s > v) & (vg <= (s - v) * self.green)
        dep = np.where(clears, r0 + v * self.cycle, s * self.green)
        z = (dep - self.flow) / self.flow_sd
        return self.flow_norm - 0.5 * quad - 0.5 * z * z + self.log_prior(x)

    def log_prior(self, x):
        v, s, r0 = x[:, 0], x[:, 1], x[:, 2]

        def g(terms, z):
            c, mean, inv = terms
            return c - (z - mean) ** 2 * inv

        uni = self.arrival_uniform
        lx = np.log(v)
        lv = np.where(v > 0.0, np.logaddexp(g(self.log_arrival, lx) - lx, uni),
                      uni)
        lr = np.logaddexp(np.logaddexp(g(self.spike, r0), g(self.residual, r0)),
                          self.residual_uniform)
        return lv + g(self.saturation, s) + lr


def reflect(y, lo, hi):
    """y folded into [lo, hi] by repeated reflection (mh_sampler.cc)."""
    w = hi - lo
    z = np.fmod(y - lo, 2.0 * w)
    z = np.where(z < 0, z + 2.0 * w, z)
    out = lo + np.where(z <= w, z, 2.0 * w - z)
    return np.where((y >= lo) & (y <= hi), y, out)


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

    def __init__(self, q, c):
        self.z0, self.dz = q.z0, q.dz
        self.z_top = q.z0 + (KNOTS - 1) * q.dz
        for name in ("lower", "upper", "gap_low", "gap_high", "slope_low",
                     "slope_high", "log_gap_low", "log_gap_high", "rate_low",
                     "rate_high", "log_rate_low", "log_rate_high"):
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
        for name in ("lower", "upper", "gap_low", "gap_high", "slope_low",
                     "slope_high", "log_gap_low", "log_gap_high", "rate_low",
                     "rate_high", "log_rate_low", "log_rate_high", "knots",
                     "margin"):
            setattr(self, name, getattr(b, name)[rows])
        self.flat_knots = self.knots.reshape(-1)
        self.flat_slopes = b.flat_slopes.reshape(len(b.lower), 3, -1)[
            rows].reshape(-1)
        self.base = np.arange(len(rows) * 3).reshape(len(rows), 3)
        self.chol = [L[rows] for L in b.chol]
        self.chol_inv = [L[rows] for L in b.chol_inv]
        self.log_norm = [a[rows] for a in b.log_norm]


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


def copula_round(rows, copula, walk, x, iterations, independence, glob, rng):
    """`iterations` MH steps of every row from x (RunRound); returns the
    draws (rows, iterations, 3) and the last state."""
    k = len(rows.cycles)
    local = np.arange(k) // CHAINS  # the copula's and walk's lane-cycle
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


def run_copula(rows, pool, x, warm_rounds, kept, rng):
    """RunCopulaRounds of lane-cycles whose rows are `rows` (CHAINS rows per
    lane-cycle, in order): returns kept draws (rows, kept, 3), or None
    where no copula could be fitted (flagged per lane-cycle)."""
    ncyc = len(rows.cycles) // CHAINS
    failed = np.zeros(ncyc, bool)
    lower, upper = rows.lower[::CHAINS], rows.upper[::CHAINS]
    for r in range(warm_rounds + 1):
        copula = Copula(pool, lower, upper)
        failed |= ~copula.ok
        walk = walk_factor(pool, lower, upper)
        last = r == warm_rounds
        if last:
            draws, x = copula_round(rows, copula, walk, x, kept,
                                    COPULA_INDEPENDENCE, COPULA_GLOBAL, rng)
            return draws, failed
        warm, x = copula_round(rows, copula, walk, x, PER_ROUND,
                               WARM_INDEPENDENCE, 0.02, rng)
        warm = warm.reshape(ncyc, CHAINS * PER_ROUND, 3)
        pool = warm if r == 0 else np.concatenate([pool, warm], axis=1)


# --- queue and delay of draws (NewellQuantities) ---------------------------

def quantities(lc, cyc, x):
    """Delay, max queue, end residual, departures and oversaturation of
    draws x (k, 3) of lane-cycles cyc (k,), all with the same factor."""
    v, s, r0 = x[:, 0], x[:, 1], x[:, 2]
    Tr, Tg, Tc = lc.red[cyc], lc.green[cyc], lc.cycle[cyc]
    Tgp, prev = lc.prev_green[cyc], lc.prev_dep[cyc]
    known = np.isfinite(prev) & (Tgp > 0)
    saturated = np.minimum(s, np.where(known, prev / Tgp, np.inf))
    rate = v + (saturated - v) * np.minimum(1.0, r0)
    prev_dep = np.where(np.isfinite(prev), prev, rate * Tgp)
    vg = r0 + v * Tr
    clears = (s > v) & (vg <= (s - v) * Tg)
    busy = np.where(clears, vg / (s - v), Tg)
    delay = r0 * Tr + 0.5 * v * Tr * Tr + vg * busy + 0.5 * (v - s) * busy ** 2
    dep = np.where(clears, r0 + v * Tc, s * Tg)
    end = np.where(clears, 0.0, vg + (v - s) * Tg)
    clear_s = Tr + busy
    kj, u, L = lc.kj[cyc], lc.u[cyc], lc.range_m[cyc]
    w = L / lc.ts[cyc]
    per_m = 1.0 / u + 1.0 / w
    halt = lc.halt[cyc]

    def back(b, vb):
        k_meet = kj - v * per_m
        xm = (vb - v * halt) / k_meet
        tm = b + xm / w
        tail = np.maximum(0.0, vb + v * (Tc - halt - b)) / np.maximum(
            kj - v / u, 1e-9)
        met = np.where(tm <= 0.0, 0.0, np.where(tm <= Tc, xm, tail))
        out = np.where(k_meet > 0.0, met, tail)
        return np.where(vb - v * halt <= 0.0, 0.0, out)

    q = back(Tr, vg)
    q = np.where((r0 > 0.0) & (Tgp > 0.0),
                 np.maximum(q, back(-Tgp, r0 + prev_dep - v * Tgp)), q)
    queue = np.minimum(q, lc.storage[cyc])
    # Realised delay: the smooth residual S r corrects the vertical queue
    # before the queue clears, where the range is not jammed.
    n = lc.n[cyc[0]]
    t, y, dt = lc.t[cyc, :n], lc.y[cyc, :n], lc.dt[cyc, :n]
    _, S = lc.factors[lc.fid[cyc[0]]]
    vc, sc, rc, ratec = (a[:, None] for a in (v, s, r0, rate))
    Trc, Tgpc = Tr[:, None], Tgp[:, None]

    def departures(tt):
        before = ratec * np.maximum(tt, -Tgpc)
        after = np.minimum(sc * np.maximum(0.0, tt - Trc), rc + vc * tt)
        return np.where(tt < 0.0, before, after)

    lead = (L / u)[:, None]
    d = departures(t)
    entered = rc + vc * (t + lead) - d
    jam = (L * kj)[:, None] + departures(t - lc.ts[cyc][:, None]) - d
    count = np.maximum(0.0, np.minimum(entered, jam))
    g = (y - count) @ S.T
    sl = t + lead
    vq = rc + vc * sl - departures(sl)
    term = dt * (np.maximum(0.0, vq + g) - vq)
    use = (sl < clear_s[:, None]) & (entered <= jam)
    # The C++ takes the prefix of samples before the clearance; the samples
    # are in time order, so the prefix is where sl < clear_s holds.
    prefix = np.cumprod(sl < clear_s[:, None], axis=1).astype(bool)
    extra = np.where(prefix & use, term, 0.0).sum(axis=1)
    corrected = np.maximum(0.0, delay + extra)
    delay = np.where(lc.correct[cyc], corrected, delay)
    return delay, queue, end, dep, ~clears


# --- summaries and diagnostics (mcmc_diagnostics.cc) -----------------------

def split(draws):
    """(n, chains, per) -> (n, 2 chains, per // 2), dropping an odd middle."""
    n, m, per = draws.shape
    h = per // 2
    return np.concatenate([draws[:, :, :h], draws[:, :, per - h:]], axis=1)


def variances(x):
    n = x.shape[2]
    means = x.mean(axis=2)
    W = x.var(axis=2, ddof=1).mean(axis=1)
    B = n * means.var(axis=1, ddof=1)
    var_plus = (n - 1) / n * W + B / n
    return means, W, var_plus, B


def rhat(x):
    _, W, var_plus, B = variances(x)
    r = np.sqrt(var_plus / W)
    return np.where(W > 0, r, np.where(B > 0, np.inf, np.nan))


def ess(x):
    """Multi-chain ESS of (k, chains, n) by Geyer's initial monotone
    sequence over pairs of autocorrelations, lag by lag for the series
    still going, as the C++ stops at the first pair that is not positive.
    (An FFT of every series at all lags measured 3x slower: most series
    stop within ten lags.)"""
    k, m, n = x.shape
    means, W, var_plus, _ = variances(x)
    c = x - means[:, :, None]
    S = m * n
    tau = np.zeros(k)
    prev = np.full(k, np.inf)
    alive = np.flatnonzero((W > 0) & (var_plus > 0))
    cw, cv = W[alive], var_plus[alive]
    cc = c[alive]
    t = 0
    while len(alive) and t + 1 < n:
        def rho(lag):
            if lag == 0:
                return 1.0
            acov = np.einsum("kmi,kmi->k", cc[:, :, :n - lag], cc[:, :, lag:])
            return 1.0 - (cw - acov / S) / cv
        pair = rho(t) + rho(t + 1)
        going = pair > 0.0
        pair = np.minimum(pair, prev[alive])
        tau[alive] += np.where(going, pair, 0.0)
        prev[alive] = pair
        t += 2
        if not going.all():
            alive, cw, cv, cc = alive[going], cw[going], cv[going], cc[going]
    tau = np.maximum(-1.0 + 2.0 * tau, 1.0 / math.log10(S))
    return np.where((W > 0) & (var_plus > 0), S / tau, np.nan)


_SCORES = {}


def rank_normal(x, sorted_out=None):
    """Normal scores of the pooled average ranks (ties share their mean
    rank: an MH chain repeats its state), per leading index."""
    shape = x.shape
    flat = x.reshape(shape[0], -1)
    R, S = flat.shape
    if S not in _SCORES:  # Phi^-1((r - 3/8) / (S + 1/4)) by 2r
        h = np.arange(2 * S + 1) / 2.0
        _SCORES[S] = special.ndtri((h - 0.375) / (S + 0.25))
    order = np.argsort(flat, axis=1)
    srt = np.take_along_axis(flat, order, 1)
    if sorted_out is not None:
        sorted_out.append(srt)
    idx = np.arange(S)
    new = np.ones((R, S), bool)
    new[:, 1:] = srt[:, 1:] != srt[:, :-1]
    last = np.ones((R, S), bool)
    last[:, :-1] = new[:, 1:]
    start = np.maximum.accumulate(np.where(new, idx, 0), axis=1)
    end = np.minimum.accumulate(np.where(last, idx, S - 1)[:, ::-1],
                                axis=1)[:, ::-1]
    z = np.empty((R, S))
    np.put_along_axis(z, order, _SCORES[S][start + end + 2], 1)
    return z.reshape(shape)


def quantile_sorted(srt, p):
    h = (srt.shape[1] - 1) * p
    lo = int(math.floor(h))
    hi = min(lo + 1, srt.shape[1] - 1)
    return srt[:, lo] + (h - lo) * (srt[:, hi] - srt[:, lo])


QUANTITIES = ["v_n", "v_s", "xi0", "delay", "max_queue", "end_residual",
              "departures"]
DIAGNOSED = 4  # v_n, v_s, r_0 and delay get R-hat and ESS
BLOCK = 8192   # draws per block of the queue model: temporaries stay small


def summarise(lc, cyc, draws):
    """Summaries of lane-cycles cyc from draws (cycles, chains, per, 3)."""
    nc, m, per, _ = draws.shape
    flat = draws.reshape(-1, 3)
    # One model run per run of repeated states (a rejection repeats one),
    # runs cut at the chains' halves as the split chains are.
    new = np.ones(flat.shape[0], bool)
    new[1:] = (flat[1:] != flat[:-1]).any(axis=1)
    new[::per] = True
    new[per // 2::per] = True
    first = np.flatnonzero(new)
    run_of = np.cumsum(new) - 1
    owner = np.repeat(cyc, m * per)[first]
    q = np.empty((5, len(first)))
    fids = lc.fid[owner]
    for f in np.unique(fids):
        sel = np.flatnonzero(fids == f)
        for b in range(0, len(sel), BLOCK):
            part = sel[b:b + BLOCK]
            out = quantities(lc, owner[part], flat[first[part]])
            for j in range(5):
                q[j, part] = out[j]
    per_draw = q[:, run_of].reshape(5, nc, m, per)
    values = np.concatenate([np.moveaxis(draws, 3, 0), per_draw[:4]])
    # Diagnostics of the first four, batched: one rank pass for the bulk
    # (whose sort gives their quantiles) and one for the folded draws, one
    # FFT pass for the three ESS. The other three need quantiles only:
    # selection, not a sort.
    k = DIAGNOSED * nc
    s = split(values[:DIAGNOSED].reshape(k, m, per))
    sorted_out = []
    z = rank_normal(s, sorted_out)
    srt4 = sorted_out[0]  # the split draws are all the draws (per is even)
    S = srt4.shape[1]
    probs = (0.05, 0.25, 0.5, 0.75, 0.95)
    kth = sorted({j for p in probs for j in (int(math.floor((S - 1) * p)),
                                             min(int(math.floor((S - 1) * p)) + 1,
                                                 S - 1))})
    rest = np.partition(values[DIAGNOSED:].reshape(-1, S), kth, axis=1)
    allq = values.reshape(7 * nc, -1)
    picked = np.concatenate([srt4, rest])
    post = [allq.mean(axis=1), allq.std(axis=1, ddof=1)] + \
        [quantile_sorted(picked, p) for p in probs]
    summary = {name: [p.reshape(7, nc)[j] for p in post]
               for j, name in enumerate(QUANTITIES)}
    med = quantile_sorted(srt4, 0.5)
    zf = rank_normal(np.abs(s - med[:, None, None]))
    r = np.maximum(rhat(z), rhat(zf))
    r = np.where(srt4[:, 0] == srt4[:, -1], np.nan, r)
    q05, q95 = quantile_sorted(srt4, 0.05), quantile_sorted(srt4, 0.95)
    e = ess(np.concatenate([z, (s <= q05[:, None, None]).astype(float),
                            (s <= q95[:, None, None]).astype(float)]))
    bulk, tail = e[:k], np.minimum(e[k:2 * k], e[2 * k:])
    r = np.where(np.isnan(r), np.inf, r).reshape(DIAGNOSED, nc)
    low = np.minimum(np.nan_to_num(bulk, nan=0.0),
                     np.nan_to_num(tail, nan=0.0)).reshape(DIAGNOSED, nc)
    summary["rhat_max"], summary["ess_min"] = r.max(axis=0), low.min(axis=0)
    summary["oversaturated_share"] = per_draw[4].reshape(nc, -1).mean(axis=1)
    return summary


def fails(summary):
    return (summary["rhat_max"] > RHAT_THRESHOLD) | \
        (summary["ess_min"] < MIN_ESS)


def first_attempt(lc, cyc, rng):
    """Laplace round, copula rounds and kept draws of lane-cycles cyc;
    returns their summary, kept draws and where no copula could be fitted."""
    nc = len(cyc)
    rows = Rows(lc, np.repeat(cyc, CHAINS))
    draws, x = laplace_chains(rows, rng)
    kept, failed = run_copula(rows, draws.reshape(nc, -1, 3), x, ROUNDS - 1,
                              KEPT, rng)
    kept = kept.reshape(nc, CHAINS, KEPT, 3)
    return summarise(lc, cyc, kept), kept, failed


def run_on(lc, cyc, prev, rng):
    """The chains of lane-cycles cyc run on from their last attempt's draws
    prev (cycles, chains, per, 3), every one now warm-up, for RETRY_FACTOR
    times as many kept draws (ContinueCopulaChains)."""
    n, _, per, _ = prev.shape
    per = int(per * RETRY_FACTOR)
    rows = Rows(lc, np.repeat(cyc, CHAINS))
    again, no_copula = run_copula(rows, prev.reshape(n, -1, 3),
                                  prev[:, :, -1].reshape(-1, 3), 0, per, rng)
    return again.reshape(n, CHAINS, per, 3), no_copula


def merge(summary, at, part, sel=slice(None)):
    for key, val in part.items():
        if isinstance(val, list):
            for a, b in zip(summary[key], val):
                a[at] = b[sel]
        else:
            summary[key][at] = val[sel]


def fit_range(args):
    """All the work of lane-cycles begin..end-1: first attempts chunk by
    chunk, then the reruns of all that failed, pooled (few rows per chunk
    would leave NumPy's per-call cost to dominate)."""
    path, begin, end, seed, chunk = args
    lc = load(path)
    rng = np.random.default_rng([seed, begin])
    n = end - begin
    summary, pending, failed = None, [], np.zeros(n, bool)
    for b in range(begin, end, chunk):
        cyc = np.arange(b, min(end, b + chunk))
        part, kept, no_copula = first_attempt(lc, cyc, rng)
        if summary is None:  # allocate from the first chunk's layout
            summary = {k: ([np.empty(n) for _ in v] if isinstance(v, list)
                           else np.empty(n)) for k, v in part.items()}
        merge(summary, cyc - begin, part)
        failed[cyc - begin] = no_copula
        bad = fails(part) & ~no_copula
        pending.append((cyc[bad] - begin, kept[bad]))
    attempts = np.ones(n, int)
    idx = np.concatenate([p[0] for p in pending])
    draws = np.concatenate([p[1] for p in pending])
    for attempt in range(1, RETRIES + 1):
        if not len(idx):
            break
        nxt_idx, nxt_draws = [], []
        for b in range(0, len(idx), chunk):
            sub = idx[b:b + chunk]
            again, no_copula = run_on(lc, sub + begin, draws[b:b + chunk], rng)
            # Where no copula fits the pool, the C++ keeps the previous
            # draws (and would fail the same fit again).
            failed[sub[no_copula]] = True
            ok = ~no_copula
            part = summarise(lc, sub[ok] + begin, again[ok])
            merge(summary, sub[ok], part)
            attempts[sub[ok]] = 1 + attempt
            bad = fails(part)
            nxt_idx.append(sub[ok][bad])
            nxt_draws.append(again[ok][bad])
        idx = np.concatenate(nxt_idx)
        draws = np.concatenate(nxt_draws) if len(idx) else None
    summary["attempts"] = attempts
    summary["proposal_failed"] = failed
    return [summary]


_CACHE = {}


def load(path, limit=None):
    if path in _CACHE:
        return _CACHE[path]
    factors, records, skipped = {}, [], 0
    with open(path) as f:
        for line in f:
            j = json.loads(line)
            if "lane" not in j:
                factors[j["factor"]] = j
            elif j["laplace"] is None:
                skipped += 1
            else:
                records.append(j)
            if limit and len(records) >= limit:
                break
    lc = LaneCycles(factors, records)
    lc.skipped = skipped
    _CACHE[path] = lc
    return lc


def check(lc):
    """The port against the C++ at the dump's check points: returns the
    largest relative error of the log density and of each quantity."""
    worst = np.zeros(5)
    for f in np.unique(lc.fid):
        cyc = np.flatnonzero(lc.fid == f)
        pts = [np.array(lc.records[i]["checks"]) for i in cyc]
        owner = np.concatenate([[i] * len(p) for i, p in zip(cyc, pts)])
        pts = np.concatenate(pts)
        rows = Rows(lc, owner)
        lp = rows.log_density(pts[:, :3])
        got = [lp] + list(quantities(lc, owner, pts[:, :3])[:2]) + \
            list(quantities(lc, owner, pts[:, :3])[2:4])
        want = [pts[:, 3], pts[:, 4], pts[:, 5], pts[:, 6], pts[:, 7]]
        for j in range(5):
            w = np.nan_to_num(want[j], nan=-np.inf)
            g = got[j]
            both_inf = np.isinf(w) & np.isinf(g) & (np.sign(w) == np.sign(g))
            err = np.where(both_inf, 0.0,
                           np.abs(g - w) / (1.0 + np.abs(w)))
            worst[j] = max(worst[j], np.nan_to_num(err, nan=np.inf).max())
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dump")
    ap.add_argument("--out", help="CSV of the lane-cycle summaries")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--chunk", type=int, default=1024,
                    help="lane-cycles vectorised together")
    ap.add_argument("--limit", type=int,
                    help="only the first N lane-cycles (for tests)")
    ap.add_argument("--check", action="store_true",
                    help="compare with the C++ at the dump's check points")
    a = ap.parse_args()
    t0 = time.perf_counter()
    lc = load(a.dump, a.limit)
    t_load = time.perf_counter() - t0
    n = len(lc.records)
    if a.check:
        worst = check(lc)
        names = ["log density", "delay", "max queue", "end residual",
                 "departures"]
        print("numpy_peer: check against the C++ (max relative error): " +
              ", ".join(f"{k} {v:.2e}" for k, v in zip(names, worst)))
        if (worst > 1e-9).any():
            sys.exit(1)
        return
    t1 = time.perf_counter()
    # Large contiguous ranges per worker, in chunks; each worker reloads the
    # dump (not timed apart: it is part of a worker's cost).
    per = -(-n // a.workers)
    jobs = [(a.dump, b, min(n, b + per), a.seed, a.chunk)
            for b in range(0, n, per)]
    if a.workers == 1:
        parts = [fit_range(jobs[0])]
    else:
        with ProcessPoolExecutor(a.workers) as ex:
            parts = list(ex.map(fit_range, jobs))
    chunks = [c for p in parts for c in p]
    t_fit = time.perf_counter() - t1
    attempts = np.concatenate([c["attempts"] for c in chunks])
    rhat_max = np.concatenate([c["rhat_max"] for c in chunks])
    ess_min = np.concatenate([c["ess_min"] for c in chunks])
    failed = np.concatenate([c["proposal_failed"] for c in chunks])
    passed = (rhat_max <= RHAT_THRESHOLD) & (ess_min >= MIN_ESS)
    print(f"numpy_peer: {n} lane-cycles ({lc.skipped} without a Laplace "
          f"approximation not ported, left out); load {t_load:.1f} s, fit "
          f"{t_fit:.1f} s with {a.workers} worker(s), "
          f"{1e3 * t_fit / max(n, 1):.3f} ms per lane-cycle; rerun "
          f"{(attempts > 1).mean():.1%}; pass R-hat and ESS "
          f"{passed.mean():.1%}; no copula {failed.sum()}")
    if a.out:
        names = QUANTITIES
        stats_ = ["mean", "sd", "q05", "q25", "q50", "q75", "q95"]
        with open(a.out, "w") as f:
            cols = ["lane", "start_s"] + [f"{q}_{s}" for q in names
                                          for s in stats_] + \
                ["rhat_max", "ess_min", "attempts"]
            f.write(",".join(cols) + "\n")
            i = 0
            for c in chunks:
                for j in range(len(c["attempts"])):
                    r = lc.records[i]
                    vals = [r["lane_id"], r["start_s"]] + \
                        [c[q][k][j] for q in names for k in range(7)] + \
                        [c["rhat_max"][j], c["ess_min"][j], c["attempts"][j]]
                    f.write(",".join(f"{v:.10g}" if isinstance(v, float) else
                                     str(v) for v in vals) + "\n")
                    i += 1
    print(f"numpy_peer_seconds {t_fit:.3f}")


if __name__ == "__main__":
    main()
