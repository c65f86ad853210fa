"""The dump's lane-cycles as arrays (LaneCycles), and the per-row
parameters of a set of chains (Rows) with the Newell cycle density."""
import json

import numpy as np

from .defaults import LOG_SQRT_2PI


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
