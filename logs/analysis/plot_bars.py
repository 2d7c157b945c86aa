#!/usr/bin/python3
"""Success-rate bars of `mpcde batch` tables (table.csv):

    plot_bars.py TABLE.csv... --out PNG [--title T]

Variants named METHOD_vSPEED (mpcde_v1.0, noyaw_v2.0, share_fov_delay_v0.5) are grouped by speed,
one bar per method (the paper's Fig. 6); any other variant gets a bar of its own. A variant in
several tables is pooled over all their runs. Each bar is labelled with its rate and run count.
"""

import argparse
import re

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import PercentFormatter  # noqa: E402

from mpcde_csv import InputError, number, read_table, run_main  # noqa: E402

SPEED_VARIANT = re.compile(r"(.+)_v(\d+(?:\.\d+)?)")


def pooled(tables):
    """{variant: (successes, runs)} over TABLES, in order of first appearance."""
    pool = {}
    for path in tables:
        t = read_table(path, {"variant": str, "runs": int, "success_rate": number})
        for line, (variant, runs, rate) in enumerate(zip(t["variant"], t["runs"], t["success_rate"]), start=2):
            if runs < 0 or (runs > 0 and not 0 <= rate <= 1):
                raise InputError(f"{path}:{line}: variant {variant}: runs {runs}, success_rate {rate} "
                                 "(expected runs >= 0 and a rate in [0, 1])")
            successes, total = pool.get(variant, (0, 0))
            pool[variant] = (successes + (round(rate * runs) if runs else 0), total + runs)
    if not pool:
        raise InputError(f"{', '.join(tables)}: no variants")
    return pool


def layout(pool):
    """Bars as (x, variant, method or None); group ticks as (x, label); the methods in order."""
    grouped, single = {}, []
    for variant in pool:
        m = SPEED_VARIANT.fullmatch(variant)
        if m:
            grouped.setdefault(float(m.group(2)), {})[m.group(1)] = variant
        else:
            single.append(variant)
    methods = list(dict.fromkeys(method for by_method in grouped.values() for method in by_method))
    width = 0.8 / max(len(methods), 1)
    bars, ticks = [], []
    for g, speed in enumerate(sorted(grouped)):
        for k, method in enumerate(methods):
            if method in grouped[speed]:
                bars.append((g + (k - (len(methods) - 1) / 2) * width, grouped[speed][method], method))
        ticks.append((g, f"{speed:g} m/s"))
    for k, variant in enumerate(single):
        bars.append((len(grouped) + k, variant, None))
        ticks.append((len(grouped) + k, variant))
    return bars, ticks, methods, width if methods else 0.6


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("tables", nargs="+", help="table.csv of mpcde batch")
    parser.add_argument("--out", required=True, help="PNG to write")
    parser.add_argument("--title", default="Success rate")
    args = parser.parse_args()
    pool = pooled(args.tables)
    bars, ticks, methods, width = layout(pool)
    colours = {m: plt.get_cmap("tab10")(k % 10) for k, m in enumerate(methods)}
    fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(bars) + 2), 4.5))
    for x, variant, method in bars:
        successes, runs = pool[variant]
        rate = successes / runs if runs else 0
        ax.bar(x, rate, width * 0.95, color=colours.get(method, "#8c8c8c"), edgecolor="black", lw=0.5)
        text = f"{100 * rate:.0f}%\n({runs} runs)" if runs else "no runs"
        ax.text(x, rate + 0.02, text, ha="center", va="bottom", fontsize=7)
        print(f"{variant}: {f'{100 * rate:.0f}%' if runs else '-'} of {runs} runs"
              + (f" (group {SPEED_VARIANT.fullmatch(variant).group(2)} m/s, method {method})" if method else ""))
    ax.set_xticks([x for x, _ in ticks], [label for _, label in ticks])
    ax.set_ylim(0, 1.2)
    ax.yaxis.set_major_formatter(PercentFormatter(1.0))
    ax.set_yticks([0, 0.25, 0.5, 0.75, 1.0])
    ax.set_ylabel("success rate")
    ax.set_title(args.title)
    if methods:
        ax.legend(handles=[plt.Rectangle((0, 0), 1, 1, color=colours[m]) for m in methods], labels=methods,
                  loc="upper right", fontsize=8, ncol=min(len(methods), 4))
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=130)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    run_main("plot_bars.py", main)
