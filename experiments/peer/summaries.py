"""Queue and delay of draws (NewellQuantities), posterior summaries and
the convergence diagnostics (mcmc_diagnostics.cc)."""
import math

import numpy as np
from scipy import special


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
