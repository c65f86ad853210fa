#!/usr/bin/python3
"""The tables and plots of experiments/table1.sh from OUT/eval and OUT/policies.

   experiments/table1_report.py OUT

Writes OUT/table1.csv (every closed-loop run), OUT/table1.md (per controller:
mean and sd over days and seeds of total delay, delay per served vehicle and
total queue; the paired difference against the best conventional controller
with a 95% t interval over days, seeds averaged within a day),
OUT/paired.svg (those differences) and OUT/learning_curves.svg (each
learner's losses against gradient steps, mean over seeds, from
train_log.csv).
"""
import glob
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from scipy import stats  # noqa: E402

CONVENTIONAL = ["fixed", "webster", "balance", "max-pressure", "tod",
                "max-pressure-tod"]


def runs(out):
    rows = []
    for f in sorted(glob.glob(f"{out}/eval/*/evaluation.csv")):
        e = pd.read_csv(f, comment="#")
        e["controller"] = e.controller.str.replace(r"^policy_", "", regex=True)
        rows.append(e)
    if not rows:
        sys.exit(f"table1_report: no {out}/eval/*/evaluation.csv")
    e = pd.concat(rows, ignore_index=True)
    failed = e[e.exit_code != 0]
    if len(failed):
        print(f"table1_report: {len(failed)} failed runs left out:\n{failed}",
              file=sys.stderr)
    e = e[e.exit_code == 0].copy()
    e["seed"] = e.controller.str.extract(r"_s(\d+)$")[0].fillna(0).astype(int)
    e["name"] = e.controller.str.replace(r"_s\d+$", "", regex=True)
    e["delay_s_per_veh"] = e.total_delay_veh_s / e.served_veh
    return e


def paired(by_day, name, ref):
    """Mean per-day % difference of name against ref, and its 95% half-width."""
    d = (by_day.loc[name].total_delay_veh_s / ref - 1).dropna() * 100
    k = len(d)
    h = stats.t.ppf(0.975, k - 1) * d.std() / math.sqrt(k) if k > 1 else math.nan
    return d.mean(), h, k


def table(e, out):
    by_day = e.groupby(["name", "day"])[["total_delay_veh_s"]].mean()
    present = [n for n in CONVENTIONAL if n in by_day.index.get_level_values(0)]
    best = min(present, key=lambda n: by_day.loc[n].total_delay_veh_s.mean())
    ref = by_day.loc[best].total_delay_veh_s
    # BC imitates the behaviour controller with the learners' policy class,
    # so a learner's gain over BC is what its value learning adds.
    has_bc = "bc" in by_day.index.get_level_values(0)
    bc = by_day.loc["bc"].total_delay_veh_s if has_bc else None
    rows = []
    for n, g in e.groupby("name"):
        dm, h, k = paired(by_day, n, ref)
        bm, bh, _ = (paired(by_day, n, bc) if has_bc and n not in CONVENTIONAL
                     else (math.nan, math.nan, 0))
        # The interval is over days; the seeds' spread is its own column.
        per_seed = [(gs.set_index("day").total_delay_veh_s / ref - 1).mean() * 100
                    for _, gs in g.groupby("seed")]
        rows.append(dict(name=n, runs=len(g), days=k, bc_diff=bm, bc_half=bh,
                         seed_lo=min(per_seed), seed_hi=max(per_seed),
                         seeds=g.seed.nunique(),
                         delay=g.total_delay_veh_s.mean(),
                         delay_sd=g.total_delay_veh_s.std(),
                         s_per_veh=g.delay_s_per_veh.mean(),
                         queue=g.total_queue_m.mean(),
                         queue_sd=g.total_queue_m.std(), diff=dm, half=h))
    t = pd.DataFrame(rows).sort_values("delay")
    num = lambda v: "n/a" if math.isnan(v) else f"{v:,.0f}".replace(",", " ")
    lines = [f"Best conventional controller: {best}.", "",
             "| controller | runs (days x seeds) | total delay (veh s) | sd | "
             "delay (s/veh) | total queue (m) | sd | "
             f"vs {best}, paired [95%] | seeds' range | vs bc, paired [95%] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in t.itertuples():
        diff = ("0 (reference)" if r.name == best else
                f"{r.diff:+.1f}% [{r.diff - r.half:+.1f}, {r.diff + r.half:+.1f}]")
        vs_bc = ("" if math.isnan(r.bc_diff) or r.name == "bc" else
                 f"{r.bc_diff:+.1f}% [{r.bc_diff - r.bc_half:+.1f}, "
                 f"{r.bc_diff + r.bc_half:+.1f}]")
        lines.append(f"| {r.name} | {r.runs} ({r.days} x {r.seeds or 1}) | "
                     f"{num(r.delay)} | {num(r.delay_sd)} | {r.s_per_veh:.1f} | "
                     f"{num(r.queue)} | {num(r.queue_sd)} | {diff} | "
                     + (f"{r.seed_lo:+.1f} to {r.seed_hi:+.1f}% | "
                        if r.seeds > 1 else " | ") + f"{vs_bc} |")
    open(f"{out}/table1.md", "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return t, best


def paired_plot(t, best, out):
    t = t[t.name != best].sort_values("diff")
    fig, ax = plt.subplots(figsize=(7, 0.35 * len(t) + 1.2))
    y = range(len(t))
    colors = ["tab:gray" if n in CONVENTIONAL else "tab:blue" for n in t.name]
    for yi, r, c in zip(y, t.itertuples(), colors):
        ax.errorbar(r.diff, yi, xerr=r.half, fmt="o", color=c, capsize=3)
    ax.axvline(0, color="k", lw=0.8)
    ax.axvline(-3, color="tab:red", lw=0.8, ls="--", label="-3% target")
    ax.set_yticks(list(y), t.name)
    ax.set_xlabel(f"total delay vs {best}, % (paired by day, 95% t interval)")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{out}/paired.svg")


def learning_curves(out):
    logs = []
    for f in glob.glob(f"{out}/policies/*/train_log.csv"):
        base = os.path.basename(os.path.dirname(f))
        d = pd.read_csv(f, comment="#")
        d["name"] = base.removeprefix("policy_").rsplit("_s", 1)[0]
        logs.append(d)
    if not logs:
        return
    d = pd.concat(logs)
    names = sorted(d.name.unique())
    cols = [c for c in d.columns if c not in ("step", "name", "steps_per_s")]
    fig, axes = plt.subplots(1, len(cols), figsize=(4.2 * len(cols), 3.4))
    for ax, c in zip(axes, cols):
        for n in names:
            g = d[d.name == n].groupby("step")[c].mean().dropna()
            if len(g):
                ax.plot(g.index, g.values, label=n)
        ax.set_xlabel("gradient step")
        ax.set_title(f"{c} (mean over seeds)")
        ax.set_yscale("symlog")
    axes[cols.index("policy_loss")].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f"{out}/learning_curves.svg")


def main():
    out = sys.argv[1]
    e = runs(out)
    e.to_csv(f"{out}/table1.csv", index=False)
    t, best = table(e, out)
    paired_plot(t, best, out)
    learning_curves(out)


if __name__ == "__main__":
    main()
