#!/usr/bin/env python3
"""The sampler's work per lane-cycle, from an infer run's lane_cycles.csv.

  experiments/fit_work.py OUT/lane_cycles.csv [SECONDS]

Each fitted lane-cycle's `draws` and `attempts` fix what its fit ran, at
infer's defaults (experiments/peer/defaults.py, which a test keeps equal to
the C++): the Laplace round and the copula warm-up rounds, each attempt's
kept iterations, and its look part-way. An attempt that failed ran all its
kept iterations (it would have stopped at its look otherwise); the last one
stopped at its look or ran to the end. A summary is taken at every look,
and again at the end of an attempt that went past it.

Prints the chain-iterations and summaries per lane-cycle, by how the fit
ended, and with SECONDS (the run's own time, or the part of it that the
fits took) the time per lane-cycle and per chain-iteration.
"""
import collections
import csv
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "peer"))
import defaults as d  # noqa: E402


def attempt_kept(a):
    """Kept iterations per chain of attempt a (0 the first)."""
    kept = d.KEPT
    for _ in range(a):
        kept = int(kept * d.RETRY_FACTOR)
    return kept


def attempt_look(a):
    return d.EARLY_KEPT * attempt_kept(a) // d.KEPT


def work(draws, attempts):
    """(chain-iterations, summaries, draws summarised) of one fit."""
    per_chain = draws // d.CHAINS
    iterations = d.ROUNDS * d.PER_ROUND  # the Laplace and copula rounds
    summaries = summarised = 0
    for a in range(attempts):
        look, kept = attempt_look(a), attempt_kept(a)
        last = a == attempts - 1
        stopped = last and per_chain == look
        if last and per_chain not in (look, kept):
            raise ValueError(f"draws {draws} fit no attempt {a} at the defaults")
        iterations += look if stopped else kept
        summaries += 1 if stopped else 2
        summarised += look if stopped else look + kept
    return d.CHAINS * iterations, summaries, d.CHAINS * summarised


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    seconds = float(sys.argv[2]) if len(sys.argv) == 3 else None
    by_end = collections.Counter()
    total_it = total_sum = total_drawn = fits = 0
    with open(sys.argv[1], newline="") as f:
        for row in csv.DictReader(f):
            if row["status"] != "ok":
                continue
            draws, attempts = int(row["draws"]), int(row["attempts"])
            it, s, drawn = work(draws, attempts)
            by_end[(attempts, draws)] += 1
            total_it += it
            total_sum += s
            total_drawn += drawn
            fits += 1
    print(f"fitted lane-cycles {fits}")
    print("attempts  final draws  lane-cycles  share  chain-iterations each")
    for (attempts, draws), n in sorted(by_end.items()):
        print(f"{attempts:8d}  {draws:11d}  {n:11d}  {n / fits:5.3f}  "
              f"{work(draws, attempts)[0]:21d}")
    print(f"per lane-cycle: chain-iterations {total_it / fits:.0f}, "
          f"summaries {total_sum / fits:.2f} "
          f"({total_drawn / fits:.0f} draws summarised)")
    if seconds is not None:
        print(f"{seconds / fits * 1e6:.1f} us per lane-cycle, "
              f"{seconds / total_it * 1e9:.1f} ns per chain-iteration "
              "(everything the SECONDS include)")


if __name__ == "__main__":
    main()
