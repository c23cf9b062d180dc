#!/usr/bin/python3
"""Histograms of a live run's measured delays, one PNG per run.

Used by `ffteleop report` (lab/report/figures.cpp). Each --delays LABEL=PATH is one run's CSV as
lab/analysis/recording_analysis.cpp's delay_samples_csv() writes it: a header line, then one line
per sample with at least the columns `path` (forward | backward | round_trip) and
`delay_ms`. Writes DIR/delays-LABEL.png with three panels: forward one-way delay
(master -> slave, commands), backward one-way delay (slave -> master, states) and round
trip, each marked at its median and 99th percentile (nearest rank, as the report's
table). A path without samples (e.g. no master recording) gets an empty panel that says
so. Prints the paths written, one per line.

Runs with Debian's /usr/bin/python3 (matplotlib + numpy), no display needed. Bad input:
one line on stderr, exit 1.
"""

import argparse
import csv
import math
import os
import re
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")  # headless: the lab and CI have no display
import matplotlib.pyplot as plt  # noqa: E402  (must follow matplotlib.use)

PROG = "plot_delays.py"

REQUIRED_COLUMNS = ("path", "delay_ms")
PATHS = (
    ("forward", "forward one-way delay (master \u2192 slave, commands)", "#1f77b4"),
    ("backward", "backward one-way delay (slave \u2192 master, states)", "#d62728"),
    ("round_trip", "round trip (state reception \u2212 echoed command stamp)", "#2ca02c"),
)
LABEL_PATTERN = re.compile(r"[A-Za-z0-9._-]+")

FIG_SIZE_IN = (6.4, 7.2)
DPI = 120
MAX_BINS = 80


class DelayError(Exception):
    """A delay CSV cannot be used; the message names the file and the reason."""


def parse_delays_arg(text):
    """argparse type for LABEL=PATH (split at the first '=')."""
    label, sep, path = text.partition("=")
    if not sep or not label or not path:
        raise argparse.ArgumentTypeError(f"expected LABEL=PATH, got '{text}'")
    if not LABEL_PATTERN.fullmatch(label):
        raise argparse.ArgumentTypeError(
            f"label '{label}': only letters, digits, '.', '_' and '-' (it names the PNG)")
    return label, path


def read_delays(path):
    """{path name: float array of delays in ms} for every path in PATHS."""
    if os.path.isdir(path):
        raise DelayError(f"{path}: is a directory, not a delay CSV")
    samples = {name: [] for name, _, _ in PATHS}
    try:
        with open(path, newline="", encoding="utf-8") as stream:
            reader = csv.reader(stream)
            header = next(reader, None)
            if not header:
                raise DelayError(f"{path}: empty file (no header line)")
            header = [name.strip() for name in header]
            missing = [name for name in REQUIRED_COLUMNS if name not in header]
            if missing:
                raise DelayError(f"{path}: missing column{'s' if len(missing) > 1 else ''} "
                                 f"{', '.join(missing)} (header: {','.join(header)})")
            i_path, i_delay = (header.index(name) for name in REQUIRED_COLUMNS)
            for row in reader:
                line = reader.line_num
                if not row:
                    continue
                if len(row) <= max(i_path, i_delay):
                    raise DelayError(f"{path}:{line}: {len(row)} fields, expected "
                                     f"{len(header)}")
                which = row[i_path].strip()
                if which not in samples:
                    raise DelayError(f"{path}:{line}: path '{which}': expected forward, "
                                     "backward or round_trip")
                try:
                    delay = float(row[i_delay])
                except ValueError:
                    raise DelayError(f"{path}:{line}: delay_ms '{row[i_delay]}' is not a "
                                     "number") from None
                if not math.isfinite(delay):
                    raise DelayError(f"{path}:{line}: delay_ms '{row[i_delay]}' is not finite")
                samples[which].append(delay)
    except FileNotFoundError as err:
        raise DelayError(f"{path}: no such file") from err
    except OSError as err:
        raise DelayError(f"{path}: cannot read ({err.strerror})") from err
    except UnicodeDecodeError as err:
        raise DelayError(f"{path}: not a text CSV ({err.reason})") from err
    except csv.Error as err:
        raise DelayError(f"{path}: malformed CSV ({err})") from err
    return {name: np.asarray(values, dtype=float) for name, values in samples.items()}


def nearest_rank(sorted_values, percent):
    """The smallest sample with at least percent % of the samples at or below it."""
    n = sorted_values.size
    rank = max(1, (percent * n + 99) // 100)
    return float(sorted_values[rank - 1])


def bin_edges(values):
    """Histogram bins: numpy's 'auto' rule, at most MAX_BINS, never zero width."""
    low, high = float(values.min()), float(values.max())
    if high - low < 1e-6:  # constant delay (to the ns): one bar around it
        return np.array([low - 0.05, high + 0.05])
    edges = np.histogram_bin_edges(values, bins="auto")
    if edges.size - 1 > MAX_BINS:
        edges = np.linspace(low, high, MAX_BINS + 1)
    return edges


def draw_panel(ax, values, heading, colour):
    ax.grid(True, alpha=0.3)
    ax.set_title(heading, fontsize=9, loc="left")
    ax.set_ylabel("samples")
    if values.size == 0:
        ax.text(0.5, 0.5, "no samples in these recordings", transform=ax.transAxes,
                ha="center", va="center", fontsize=9, color="0.4", style="italic")
        ax.set_xticks([])
        ax.set_yticks([])
        return
    ordered = np.sort(values)
    counts, _, _ = ax.hist(ordered, bins=bin_edges(ordered), color=colour, alpha=0.8,
                           edgecolor="none")
    # Tails matter more than the bulk here: a log count axis shows single samples. The
    # headroom above the tallest bar keeps the statistics box off the bars.
    ax.set_yscale("log")
    ax.set_ylim(0.5, max(float(counts.max()), 1.0) * 30.0)
    ax.ticklabel_format(axis="x", useOffset=False)
    p50, p99 = nearest_rank(ordered, 50), nearest_rank(ordered, 99)
    ax.axvline(p50, color="black", linestyle="-", linewidth=0.9)
    ax.axvline(p99, color="black", linestyle="--", linewidth=0.9)
    stats = (f"n = {ordered.size}   mean {ordered.mean():.3f} ms   "
             f"p50 (—) {p50:.3f} ms   p99 (- -) {p99:.3f} ms   max {ordered[-1]:.3f} ms")
    ax.text(0.5, 0.96, stats, transform=ax.transAxes, ha="center", va="top", fontsize=7.5,
            bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85,
                  "edgecolor": "0.8"})


def plot_run(label, samples, out_dir, title_suffix):
    fig, axes = plt.subplots(len(PATHS), 1, figsize=FIG_SIZE_IN, constrained_layout=True)
    for ax, (name, heading, colour) in zip(axes, PATHS):
        draw_panel(ax, samples[name], heading, colour)
    axes[-1].set_xlabel("delay [ms]")
    heading = f"Measured delays \u2014 {label}"
    if title_suffix:
        heading += f" \u2014 {title_suffix}"
    fig.suptitle(heading, fontsize=10)
    path = os.path.join(out_dir, f"delays-{label}.png")
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def build_parser():
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Draw histograms of the measured forward, backward and round-trip "
                    "delays of live runs, one PNG per run.")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="output directory (created if missing)")
    parser.add_argument("--delays", action="append", required=True, type=parse_delays_arg,
                        metavar="LABEL=PATH",
                        help="a run's per-sample delay CSV; repeat for each run "
                             "(writes DIR/delays-LABEL.png)")
    parser.add_argument("--title-suffix", default="", metavar="TEXT",
                        help="appended to every figure title")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    labels = [label for label, _ in args.delays]
    duplicates = sorted({label for label in labels if labels.count(label) > 1})
    if duplicates:
        print(f"{PROG}: label {', '.join(duplicates)} given twice (each names one PNG)",
              file=sys.stderr)
        return 2
    try:
        runs = [(label, read_delays(path)) for label, path in args.delays]
    except DelayError as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 1
    written = []
    try:
        os.makedirs(args.out, exist_ok=True)
        for label, samples in runs:
            written.append(plot_run(label, samples, args.out, args.title_suffix))
    except OSError as err:
        print(f"{PROG}: {err.filename or args.out}: cannot write ({err.strerror})",
              file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
