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
    the copula (90%), uniformly over the box (2%) or by a random walk;
  - the Gaussian copula with 9 quantile knots per coordinate, exponential
    tails to the box, and a wide defensive component (25%, x2);
  - the realised queue and delay of every distinct draw;
  - posterior mean, sd and 5/25/50/75/95% quantiles of 7 quantities, and
    rank-normalised split R-hat, bulk and tail ESS of 4 (Vehtari et al.
    2021; ESS lag by lag, Geyer's initial monotone sequence);
  - up to two reruns where R-hat > 1.01 or ESS < 400: a copula fitted to
    every draw so far, twice the kept draws of the attempt before, looked
    at after the same share of them.
It differs from the C++ in its random numbers (NumPy's PCG64, not
mt19937_64 and Boost's distributions), so its draws agree in distribution,
not bit for bit. `--check` compares its log density and draw quantities
with the C++'s at the dump's check points.

Lane-cycles are processed in chunks (--chunk) to bound memory, and the
reruns of all chunks together; --workers splits the lane-cycles over
processes (NumPy and BLAS themselves run one thread each, as
OPENBLAS_NUM_THREADS=1 set here makes them). The stages live in peer/:
lane_cycles (the dump, the density), copula, chains, summaries.

usage: numpy_peer.py DUMP [--out CSV] [--seed S] [--workers W] [--chunk N]
                          [--limit N] [--check]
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
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer.chains import copula_round, laplace_chains, warm_copula  # noqa
from peer.defaults import (CHAINS, COPULA_GLOBAL,  # noqa: E402
                           COPULA_INDEPENDENCE, EARLY_KEPT, KEPT, MIN_ESS,
                           RERUN_INDEPENDENCE, RETRIES, RETRY_FACTOR,
                           RHAT_THRESHOLD, ROUNDS)
from peer.lane_cycles import Rows, load  # noqa: E402
from peer.summaries import QUANTITIES, quantities, summarise  # noqa: E402


def fails(summary):
    return (summary["rhat_max"] > RHAT_THRESHOLD) | \
        (summary["ess_min"] < MIN_ESS)


def kept_with_look(lc, cyc, rows, copula, walk, x, kept, look, independence,
                   rng):
    """The kept iterations of lane-cycles cyc, summarised after `look` of
    them: those whose summary passes R-hat and ESS stop there, the others
    run on to `kept` and are summarised again. Returns the summary of all,
    and the kept draws (cycles, chains, kept, 3) of those that ran on with
    their positions in cyc."""
    nc = len(cyc)
    if not 0 < look < kept:
        draws, _ = copula_round(rows, copula, walk, x, kept, independence,
                                COPULA_GLOBAL, rng)
        draws = draws.reshape(nc, CHAINS, kept, 3)
        return summarise(lc, cyc, draws), draws, np.arange(nc)
    early, x = copula_round(rows, copula, walk, x, look, independence,
                            COPULA_GLOBAL, rng)
    early = early.reshape(nc, CHAINS, look, 3)
    summary = summarise(lc, cyc, early)
    on = np.flatnonzero(fails(summary))
    if not len(on):
        return summary, early[:0], on
    sel = (on[:, None] * CHAINS + np.arange(CHAINS)).reshape(-1)
    more, _ = copula_round(Rows(lc, rows.cycles[sel]), copula, walk, x[sel],
                           kept - look, independence, COPULA_GLOBAL, rng,
                           local=sel // CHAINS)
    draws = np.concatenate(
        [early[on], more.reshape(len(on), CHAINS, kept - look, 3)], axis=2)
    merge(summary, on, summarise(lc, cyc[on], draws))
    return summary, draws, on


def first_attempt(lc, cyc, rng):
    """Laplace round, copula rounds and kept draws of lane-cycles cyc;
    returns their summary, the kept draws of those that ran past the look
    with their positions in cyc, and where no copula could be fitted."""
    nc = len(cyc)
    rows = Rows(lc, np.repeat(cyc, CHAINS))
    draws, x = laplace_chains(rows, rng)
    copula, walk, x, failed = warm_copula(rows, draws.reshape(nc, -1, 3), x,
                                          ROUNDS - 1, rng)
    summary, kept, on = kept_with_look(lc, cyc, rows, copula, walk, x, KEPT,
                                       EARLY_KEPT, COPULA_INDEPENDENCE, rng)
    return summary, kept, on, failed


def run_on(lc, cyc, prev, rng):
    """The chains of lane-cycles cyc run on from their last attempt's draws
    prev (cycles, chains, per, 3), every one now warm-up, for RETRY_FACTOR
    times as many kept draws (ContinueCopulaChains), looked at after the
    first attempt's share of them. Returns what kept_with_look does, and
    where no copula could be fitted."""
    n, _, per, _ = prev.shape
    per = int(per * RETRY_FACTOR)
    rows = Rows(lc, np.repeat(cyc, CHAINS))
    copula, walk, x, no_copula = warm_copula(
        rows, prev.reshape(n, -1, 3), prev[:, :, -1].reshape(-1, 3), 0, rng)
    summary, again, on = kept_with_look(lc, cyc, rows, copula, walk, x, per,
                                        EARLY_KEPT * per // KEPT,
                                        RERUN_INDEPENDENCE, rng)
    return summary, again, on, no_copula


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
        part, kept, on, no_copula = first_attempt(lc, cyc, rng)
        if summary is None:  # allocate from the first chunk's layout
            summary = {k: ([np.empty(n) for _ in v] if isinstance(v, list)
                           else np.empty(n)) for k, v in part.items()}
        merge(summary, cyc - begin, part)
        failed[cyc - begin] = no_copula
        # Only those that ran past the look can have failed.
        bad = (fails(part) & ~no_copula)[on]
        pending.append((cyc[on][bad] - begin, kept[bad]))
    attempts = np.ones(n, int)
    idx = np.concatenate([p[0] for p in pending])
    draws = np.concatenate([p[1] for p in pending])
    for attempt in range(1, RETRIES + 1):
        if not len(idx):
            break
        nxt_idx, nxt_draws = [], []
        for b in range(0, len(idx), chunk):
            sub = idx[b:b + chunk]
            part, again, on, no_copula = run_on(lc, sub + begin,
                                                draws[b:b + chunk], rng)
            # Where no copula fits the pool, the C++ keeps the previous
            # draws (and would fail the same fit again).
            failed[sub[no_copula]] = True
            ok = ~no_copula
            merge(summary, sub[ok], part, ok)
            attempts[sub[ok]] = 1 + attempt
            bad = (fails(part) & ok)[on]
            nxt_idx.append(sub[on][bad])
            nxt_draws.append(again[bad])
        idx = np.concatenate(nxt_idx)
        draws = np.concatenate(nxt_draws) if len(idx) else None
    summary["attempts"] = attempts
    summary["proposal_failed"] = failed
    return [summary]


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
        # delay, max queue, end residual, departures (the C++'s order)
        got = [lp] + list(quantities(lc, owner, pts[:, :3])[:4])
        want = [pts[:, j] for j in range(3, 8)]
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
