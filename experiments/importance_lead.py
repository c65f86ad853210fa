#!/usr/bin/python3
"""A lead measured with the NumPy peer (BENCHMARKS.md, "Against a NumPy
peer"): importance sampling from the copula that the warm-up fits, in place
of the 4 x 700 kept MH iterations.

For every lane-cycle of a dump (infer --dump-fit-inputs) it runs:
- the peer's warm-up: a Laplace round and two copula rounds;
- the copula that the kept round would use, mixed with 2% uniform over the
  box, and N i.i.d. draws from it weighted by p/q.
It reports, at N = 400, 800 and 1 600:
- the importance ESS, (sum w)^2 / sum w^2;
- the Hill estimate of the weights' tail index, on the top min(N/5, 3 sqrt N);
- the weighted posterior means against infer's MH estimates (its
  lane_cycles.csv).

usage: importance_lead.py DUMP LANE_CYCLES_CSV [LIMIT [PER_LANE_CYCLE_CSV]]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy_peer  # noqa: E402,F401  (re-executes with its malloc settings)
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from peer.chains import copula_round, laplace_chains, walk_factor  # noqa: E402
from peer.copula import Copula  # noqa: E402
from peer.defaults import CHAINS, PER_ROUND  # noqa: E402
from peer.lane_cycles import Rows, load  # noqa: E402
from peer.summaries import quantities  # noqa: E402

dump, est = sys.argv[1], sys.argv[2]
limit = int(sys.argv[3]) if len(sys.argv) > 3 else None
N, BLOCK, CHUNK = 1600, 200, 1024
lc = load(dump, limit)
n = len(lc.records)
rng = np.random.default_rng(7)
logw = np.empty((n, N))
draws = np.empty((n, N, 3))
delay = np.empty((n, N))
failed = np.zeros(n, bool)
for b in range(0, n, CHUNK):
    cyc = np.arange(b, min(n, b + CHUNK))
    nc = len(cyc)
    rows = Rows(lc, np.repeat(cyc, CHAINS))
    d, x = laplace_chains(rows, rng)
    pool = d.reshape(nc, -1, 3)
    lower, upper = rows.lower[::CHAINS], rows.upper[::CHAINS]
    for r in range(2):
        cop = Copula(pool, lower, upper)
        failed[cyc] |= ~cop.ok
        walk = walk_factor(pool, lower, upper)
        warm, x = copula_round(rows, cop, walk, x, PER_ROUND, 0.9, 0.02, rng)
        warm = warm.reshape(nc, -1, 3)
        pool = warm if r == 0 else np.concatenate([pool, warm], axis=1)
    cop = Copula(pool, lower, upper)
    failed[cyc] |= ~cop.ok
    block_rows = Rows(lc, np.repeat(cyc, BLOCK))
    bound = cop.bind(np.repeat(np.arange(nc), BLOCK))
    lo, hi = block_rows.lower, block_rows.upper
    log_vol = np.log(hi - lo).sum(axis=1)
    for k in range(0, N, BLOCK):
        y, lq = bound.draw(rng)
        uni = rng.random(len(y)) < 0.02
        y[uni] = lo[uni] + (hi - lo)[uni] * rng.random((uni.sum(), 3))
        lq_c = bound.log_density(y)
        lq = np.logaddexp(np.log(0.98) + lq_c, np.log(0.02) - log_vol)
        lp = block_rows.log_density(y)
        lp = np.where(np.isnan(lp), -np.inf, lp)
        logw[cyc, k:k + BLOCK] = (lp - lq).reshape(nc, BLOCK)
        draws[cyc, k:k + BLOCK] = y.reshape(nc, BLOCK, 3)
        owner = np.repeat(cyc, BLOCK)
        q = np.empty(len(y))
        for f in np.unique(lc.fid[owner]):
            sel = np.flatnonzero(lc.fid[owner] == f)
            q[sel] = quantities(lc, owner[sel], y[sel])[0]
        delay[cyc, k:k + BLOCK] = q.reshape(nc, BLOCK)
    print(f"{b + nc} of {n}", file=sys.stderr)

cpp = pd.read_csv(est)
cpp = cpp[cpp.status == "ok"].rename(columns={"cycle_start_s": "start_s"})
key = pd.DataFrame({"lane": [r["lane_id"] for r in lc.records],
                    "start_s": [r["start_s"] for r in lc.records]})
m = key.merge(cpp, on=["lane", "start_s"], how="left")
print(f"{n} lane-cycles; no copula {failed.sum()}")
for n_use in (400, 800, 1600):
    lw = logw[:, :n_use]
    w = np.exp(lw - lw.max(axis=1, keepdims=True))
    ess = w.sum(axis=1) ** 2 / (w ** 2).sum(axis=1)
    M = int(min(n_use / 5, 3 * np.sqrt(n_use)))
    top = np.sort(lw, axis=1)[:, -(M + 1):]
    hill = (top[:, 1:] - top[:, :1]).mean(axis=1)
    wn = w / w.sum(axis=1, keepdims=True)
    out = [f"N {n_use}: IS ESS median {np.median(ess):.0f} (ESS/N {np.median(ess) / n_use:.2f}),"
           f" ESS >= 400 {np.mean(ess >= 400):.1%}, tail index < 0.7 {np.mean(hill < 0.7):.1%}"]
    for name, col, sdcol, val in (("v_n", "v_n_veh_s_mean", "v_n_veh_s_sd", draws[:, :n_use, 0]),
                                  ("r0", "r0_veh_mean", "r0_veh_sd", draws[:, :n_use, 2]),
                                  ("delay", "delay_veh_s_mean", "delay_veh_s_sd", delay[:, :n_use])):
        mean = (wn * val).sum(axis=1)
        z = (mean - m[col].values) / np.maximum(m[sdcol].values, 1e-12)
        ok = ess >= 400
        out.append(f"{name} |d| <= 0.1 sd {np.mean(np.abs(z) <= 0.1):.1%} (ESS >= 400: {np.mean(np.abs(z[ok]) <= 0.1):.1%}), <= 0.25 sd {np.mean(np.abs(z) <= 0.25):.1%}")
    print("; ".join(out))

if len(sys.argv) > 4:  # per lane-cycle, at N = 1 600
    w = np.exp(logw - logw.max(axis=1, keepdims=True))
    wn = w / w.sum(axis=1, keepdims=True)
    out = key.copy()
    out["importance_ess"] = 1.0 / (wn ** 2).sum(axis=1)
    for name, col, sdcol, val in (("v_n", "v_n_veh_s_mean", "v_n_veh_s_sd", draws[:, :, 0]),
                                  ("r0", "r0_veh_mean", "r0_veh_sd", draws[:, :, 2]),
                                  ("delay", "delay_veh_s_mean", "delay_veh_s_sd", delay)):
        out[f"z_{name}"] = ((wn * val).sum(axis=1) - m[col].values) / np.maximum(
            m[sdcol].values, 1e-12)
    out.to_csv(sys.argv[4], index=False)
