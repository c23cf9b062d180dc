#!/usr/bin/python3
"""The convergence figure of an `ffteleop tune` from its convergence.csv.

figures/convergence.png: the best feasible search value so far against the
evaluation (a step line), each feasible evaluation as a dot (global stage and
local searches in their own colours), infeasible ones as crosses along the
top. A log scale when every plotted value is positive and they span more than
two decades. Prints the path of the figure it wrote.

Runs with Debian's /usr/bin/python3 (matplotlib), no display needed.
"""

import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless: the simulator and CI have no display
import matplotlib.pyplot as plt  # noqa: E402  (must follow matplotlib.use)

PROG = "plot_tune.py"
STAGE_COLORS = {"global": "tab:blue", "local": "tab:orange"}


class TuneError(Exception):
    pass


def number(text):
    try:
        return float(text) if text != "" else math.nan
    except ValueError:
        return math.nan


def read_convergence(path):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as err:
        raise TuneError(f"{path}: cannot read ({err.strerror})") from err
    if not rows:
        raise TuneError(f"{path}: no evaluations")
    missing = [c for c in ("evaluation", "stage", "value", "best_so_far", "feasible")
               if c not in rows[0]]
    if missing:
        raise TuneError(f"{path}: missing columns {', '.join(missing)}")
    for r in rows:
        r["_n"] = int(r["evaluation"])
        r["_value"] = number(r["value"])
        r["_best"] = number(r["best_so_far"])
        r["_feasible"] = r["feasible"] == "true"
    rows.sort(key=lambda r: r["_n"])
    return rows


def plot(rows, out_dir, title):
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    feasible = [r for r in rows if r["_feasible"] and math.isfinite(r["_value"])]
    plotted = [r["_value"] for r in feasible] + [r["_best"] for r in rows
                                                  if math.isfinite(r["_best"])]
    log = bool(plotted) and min(plotted) > 0 and max(plotted) / min(plotted) > 100
    for stage, color in STAGE_COLORS.items():
        xs = [r["_n"] for r in feasible if r["stage"] == stage]
        ys = [r["_value"] for r in feasible if r["stage"] == stage]
        if xs:
            ax.plot(xs, ys, ".", color=color, alpha=0.45, markersize=4,
                    label=f"{stage} evaluations")
    best = [(r["_n"], r["_best"]) for r in rows if math.isfinite(r["_best"])]
    if best:
        ax.step([b[0] for b in best], [b[1] for b in best], where="post", color="black",
                linewidth=1.6, label="best so far")
    bad = [r["_n"] for r in rows if not r["_feasible"]]
    if bad:
        ax.plot(bad, [1.0] * len(bad), "x", color="tab:red", markersize=4,
                transform=ax.get_xaxis_transform(), clip_on=False,
                label=f"infeasible ({len(bad)})")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("search value (lower is better)")
    ax.set_title(f"convergence — {title}" if title else "convergence")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "convergence.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def build_parser():
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    p.add_argument("--convergence", required=True, help="convergence.csv of the tune")
    p.add_argument("--out", required=True, help="directory for the figure")
    p.add_argument("--title", default="", help="the figure's title")
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        path = plot(read_convergence(args.convergence), args.out, args.title)
    except TuneError as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        print(f"{PROG}: {err.filename or args.out}: cannot write ({err.strerror})",
              file=sys.stderr)
        return 1
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
