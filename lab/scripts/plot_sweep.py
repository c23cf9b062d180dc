#!/usr/bin/python3
"""Summary figures and tables of an `ffteleop sweep` from its results.csv.

For each swept axis and each metric: the metric against the axis, one line per
controller (and per combination of the other axes' values, at most four), with
diverged runs drawn as crosses off the line and each controller's stability
boundary (the first axis value at which it diverged) as a dotted vertical line;
plus stability-vs-AXIS.png, which run diverged where. Writes OUT/tables.md (the
stability boundaries, which run is best per metric at each value of the first
number axis, and the metrics of every point, in the paper's units) and prints
the path of every figure it wrote, one per line.

An axis of words (e.g. `passivity`: none, tdpa, wave) is drawn as categories
in the file's order; it has no stability boundary of its own, and along the
number axes each of its values is a line of its own.

Runs with Debian's /usr/bin/python3 (matplotlib + numpy), no display needed.
"""

import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_figures as pf  # noqa: E402  (shared styles: a controller looks the same everywhere)

import matplotlib.pyplot as plt  # noqa: E402  (plot_figures selected the Agg backend)

PROG = "plot_sweep.py"
MAX_COMBINATIONS = 4

# metric column -> (label, scale to the paper's units)
METRICS = {
    "rise_time_s": ("rise time [s]", 1.0),
    "puncture_overshoot_mps": ("puncture overshoot [mm/s]", 1e3),
    "impact_force_n": ("impact force [mN]", 1e3),
    "collision_settling_s": ("collision settling, 5 % band [s]", 1.0),
    "collision_settling_20_s": ("collision settling, 20 % band [s]", 1.0),
    "control_tv_n": ("control total variation [mN]", 1e3),
    "max_abs_fc_dot_nps": ("max |dFc/dt| [mN/s]", 1e3),
    "peak_contact_force_n": ("peak contact force [mN]", 1e3),
    "max_abs_velocity_mps": ("max |velocity| [mm/s]", 1e3),
    # Transparency (docs/passivity.md, "Transparency").
    "force_error_rms_n": ("RMS force error Fm - Fd [mN]", 1e3),
    "contact_force_error_rms_n": ("RMS force error in contact [mN]", 1e3),
    "max_abs_position_drift_m": ("max |position drift| [mm]", 1e3),
    "dissipated_energy_j": ("energy dissipated by the layer [µJ]", 1e6),
}
TABLE_METRICS = ("rise_time_s", "puncture_overshoot_mps", "impact_force_n",
                 "collision_settling_s", "control_tv_n", "max_abs_velocity_mps",
                 "force_error_rms_n", "max_abs_position_drift_m", "dissipated_energy_j")
# Compared in "Best per metric" (lower is better for each; the energy a layer
# burns is its price, reported, not a contest; a run without the
# metric, e.g. never reaching v_des, or a diverged run, does not compete).
BEST_METRICS = ("force_error_rms_n", "contact_force_error_rms_n", "max_abs_position_drift_m",
                "rise_time_s", "impact_force_n", "max_abs_velocity_mps")

# Axis name -> its words in first-seen order, for an axis of words.
TEXT_ORDER = {}


class SweepError(Exception):
    pass


def number(text):
    if text == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        return math.nan


def read_results(path, axes):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as err:
        raise SweepError(f"{path}: cannot read ({err.strerror})") from err
    if not rows:
        raise SweepError(f"{path}: no results")
    missing = [c for c in ("index", "controller", "diverged", *axes) if c not in rows[0]]
    if missing:
        raise SweepError(f"{path}: missing columns {', '.join(missing)}")
    for row in rows:
        row["_index"] = int(row["index"])
    rows.sort(key=lambda r: r["_index"])
    TEXT_ORDER.clear()
    for a in axes:
        if any(r[a] != "" and math.isnan(number(r[a])) for r in rows):
            TEXT_ORDER[a] = []
            for r in rows:
                if r[a] not in TEXT_ORDER[a]:
                    TEXT_ORDER[a].append(r[a])
    for row in rows:
        row["_diverged"] = row["diverged"] == "true"
        for a in axes:
            # An axis of words sorts by its position in the file.
            row["_" + a] = TEXT_ORDER[a].index(row[a]) if a in TEXT_ORDER else number(row[a])
    return rows


def is_text(axis):
    return axis in TEXT_ORDER


def axis_text(axis, value):
    """A value of `axis` as written in the results."""
    return TEXT_ORDER[axis][value] if is_text(axis) else fmt(value)


def controllers_in(rows):
    seen = []
    for r in rows:
        if r["controller"] not in seen:
            seen.append(r["controller"])
    return seen


def combinations(rows, others):
    """The other axes' value combinations, thinned to at most MAX_COMBINATIONS."""
    combos = sorted({tuple(r["_" + a] for a in others) for r in rows})
    if len(combos) > MAX_COMBINATIONS:
        step = (len(combos) - 1) / (MAX_COMBINATIONS - 1)
        combos = [combos[round(i * step)] for i in range(MAX_COMBINATIONS)]
    return combos


def md_cell(text):
    """`text` inside a markdown table cell (a '|' would end the cell)."""
    return text.replace("|", "\\|")


def fmt(value):
    return value if isinstance(value, str) else f"{value:g}"


def series(rows, axis, others, combo, controller):
    picked = [r for r in rows if r["controller"] == controller
              and tuple(r["_" + a] for a in others) == combo]
    return sorted(picked, key=lambda r: r["_" + axis])


def boundary(points, axis):
    """(last stable value before the first diverged one, first diverged value)."""
    last_stable = None
    for r in points:
        if r["_diverged"]:
            return last_stable, r["_" + axis]
        last_stable = r["_" + axis]
    return last_stable, None


def label_for(controller, others, combo):
    name = pf.display_name(controller)
    if others:
        name += " (" + ", ".join(f"{a}={axis_text(a, v)}" for a, v in zip(others, combo)) + ")"
    return name


def plot_metric(rows, axis, others, metric, controllers, out_dir, title, written):
    label, scale = METRICS[metric]
    fig, ax = pf.new_figure()
    drawn = False
    for c_index, controller in enumerate(controllers):
        colour, _ = pf.style_for(controller, c_index)
        for k, combo in enumerate(combinations(rows, others)):
            points = series(rows, axis, others, combo, controller)
            if not points:
                continue
            linestyle = pf.OTHER_LINESTYLES[k % len(pf.OTHER_LINESTYLES)]
            if not others:
                linestyle = pf.style_for(controller, c_index)[1]
            x = [r["_" + axis] for r in points]
            y = [number(r[metric]) * scale for r in points]
            stable_y = [v if not r["_diverged"] else math.nan for v, r in zip(y, points)]
            # Dashed lines on top: B often lies exactly under C (docs/model.md §7).
            ax.plot(x, stable_y, color=colour, linestyle=linestyle, marker="o", markersize=3,
                    label=label_for(controller, others, combo),
                    zorder=3 if linestyle == "--" else 2)
            bad = [(xi, yi) for xi, yi, r in zip(x, y, points) if r["_diverged"]]
            if bad:
                ax.plot([b[0] for b in bad], [b[1] for b in bad], color=colour, linestyle="none",
                        marker="x", markersize=6)
            first_bad = None if is_text(axis) else boundary(points, axis)[1]
            if first_bad is not None:
                ax.axvline(first_bad, color=colour, linestyle=":", linewidth=1.2)
            drawn = drawn or any(math.isfinite(v) for v in y)
    text_ticks(ax, axis)
    ax.set_xlabel(axis)
    ax.set_ylabel(label)
    ax.set_title(pf.title(f"{label.split(' [')[0]} vs {axis}", title), fontsize=10)
    if not drawn:
        ax.text(0.5, 0.5, "no run has this metric (e.g. no contact)", transform=ax.transAxes,
                ha="center", va="center", color="0.4")
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        ax.legend(fontsize=7, loc="best")
    ax.text(0.99, 0.01, "x: diverged   dotted: stability boundary", transform=ax.transAxes,
            ha="right", va="bottom", fontsize=6, color="0.4")
    pf.save(fig, out_dir, f"{metric}-vs-{axis}.png", written)


def text_ticks(ax, axis):
    if is_text(axis):
        ax.set_xticks(range(len(TEXT_ORDER[axis])))
        ax.set_xticklabels(TEXT_ORDER[axis])


def plot_stability(rows, axis, others, controllers, out_dir, title, written):
    fig, ax = pf.new_figure()
    labels = []
    for c_index, controller in enumerate(controllers):
        for combo in combinations(rows, others):
            points = series(rows, axis, others, combo, controller)
            if not points:
                continue
            y = len(labels)
            labels.append(label_for(controller, others, combo))
            for r in points:
                ax.plot(r["_" + axis], y, linestyle="none",
                        marker="x" if r["_diverged"] else "o",
                        color="#d62728" if r["_diverged"] else "#2ca02c", markersize=5)
    text_ticks(ax, axis)
    ax.set_yticks(range(len(labels)))
    ax.set_yticklabels(labels, fontsize=7)
    ax.set_ylim(-0.5, len(labels) - 0.5)
    ax.set_xlabel(axis)
    ax.set_title(pf.title(f"stable (o) and diverged (x) runs vs {axis}", title), fontsize=10)
    pf.save(fig, out_dir, f"stability-vs-{axis}.png", written)


def markdown_tables(rows, axes, controllers, divergence_speed):
    out = ["## Stability boundary", "",
           f"A run counts as diverged when it goes non-finite or its |velocity| exceeds "
           f"{divergence_speed * 1e3:g} mm/s. The boundary is the first value of the axis at "
           f"which the controller diverged, the others held.", ""]
    if not axes:
        diverged = [r["controller"] for r in rows if r["_diverged"]]
        out += ["No axis is swept (one point per controller). Diverged: "
                + (", ".join(diverged) if diverged else "none") + ".", ""]
    for axis in (a for a in axes if not is_text(a)):
        others = [a for a in axes if a != axis]
        out += [f"| {axis}: controller | last stable | first diverged |", "|---|---|---|"]
        for controller in controllers:
            for combo in sorted({tuple(r["_" + a] for a in others) for r in rows}):
                points = series(rows, axis, others, combo, controller)
                if not points:
                    continue
                stable, bad = boundary(points, axis)
                out.append(f"| {label_for(controller, others, combo)} | "
                           f"{'—' if stable is None else fmt(stable)} | "
                           f"{'none diverged' if bad is None else fmt(bad)} |")
        out.append("")
    out += best_tables(rows, axes, controllers)
    out += ["## Metrics of every point", "",
            "Units as in the paper: mm/s, mN, s; position drift mm, energy µJ. An empty cell: "
            "the metric does not apply (no puncture, no contact, never settled).", ""]
    header = [*axes, "controller", "diverged", *(md_cell(METRICS[m][0]) for m in TABLE_METRICS)]
    out += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        cells = [axis_text(a, r["_" + a]) for a in axes] + [r["controller"],
                                                  "**yes**" if r["_diverged"] else "no"]
        for m in TABLE_METRICS:
            v = number(r.get(m, "")) * METRICS[m][1]
            cells.append(f"{v:.4g}" if math.isfinite(v) else "")
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def best_tables(rows, axes, controllers):
    """Which run is best per metric at each value of the first number axis (the
    other number axes held, every controller and value of the words axes
    competing), and how often each value of a words axis wins, per controller."""
    numeric = [a for a in axes if not is_text(a)]
    text = [a for a in axes if is_text(a)]
    if not numeric or (len(controllers) < 2 and not text):
        return []
    axis, held = numeric[0], numeric[1:]
    metrics = [m for m in BEST_METRICS if m in rows[0]
               and any(math.isfinite(number(r[m])) and number(r[m]) != 0 for r in rows)]
    out = ["## Best per metric", "",
           f"At each {axis}: the stable run with the lowest value of each metric, among every "
           "controller" + (" and " + ", ".join(text) if text else "") + " (ties: each listed). "
           "Runs that diverged or lack the metric (e.g. never reached v_des) do not compete; "
           "— : no run qualifies.", ""]
    for held_combo in sorted({tuple(r["_" + a] for a in held) for r in rows}):
        if held:
            out += ["**" + ", ".join(f"{a}={axis_text(a, v)}" for a, v in zip(held, held_combo))
                    + "**", ""]
        header = [axis] + [md_cell(METRICS[m][0]) for m in metrics]
        out += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for value in sorted({r["_" + axis] for r in rows}):
            here = [r for r in rows if r["_" + axis] == value
                    and tuple(r["_" + a] for a in held) == held_combo]
            cells = [fmt(value)]
            for m in metrics:
                ok = [r for r in here if not r["_diverged"] and math.isfinite(number(r[m]))]
                if not ok:
                    cells.append("—")
                    continue
                best = min(number(r[m]) for r in ok)
                winners = [label_for(r["controller"], text, tuple(r["_" + a] for a in text))
                           for r in ok if number(r[m]) <= best * (1 + 1e-9) + 1e-15]
                cells.append(f"{best * METRICS[m][1]:.3g}: " + "; ".join(winners))
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    for t in text:
        out += [f"### Which {t} wins, per controller", "",
                f"For each controller, at each {axis}" + (" and " + ", ".join(held) if held else "")
                + f" and each metric above: the {t} with the lowest value among the stable runs "
                f"of that controller (a tie counts for each). Stable: runs of that {t} that did "
                "not diverge.", ""]
        words = TEXT_ORDER[t]
        header = ["controller"] + [f"{w}: wins" for w in words] + [f"{w}: stable" for w in words]
        out += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        rest = [a for a in axes if a != t]
        for controller in controllers:
            mine = [r for r in rows if r["controller"] == controller]
            wins = [0] * len(words)
            for combo in sorted({tuple(r["_" + a] for a in rest) for r in mine}):
                group = [r for r in mine if tuple(r["_" + a] for a in rest) == combo]
                for m in metrics:
                    ok = [r for r in group if not r["_diverged"] and math.isfinite(number(r[m]))]
                    if len(ok) < 2:
                        continue
                    best = min(number(r[m]) for r in ok)
                    for r in ok:
                        if number(r[m]) <= best * (1 + 1e-9) + 1e-15:
                            wins[r["_" + t]] += 1
            stable = [sum(1 for r in mine if r["_" + t] == i and not r["_diverged"])
                      for i in range(len(words))]
            total = [sum(1 for r in mine if r["_" + t] == i) for i in range(len(words))]
            out.append("| " + " | ".join([pf.display_name(controller)] + [str(w) for w in wins]
                                         + [f"{s} of {n}" for s, n in zip(stable, total)]) + " |")
        out.append("")
    return out


def build_parser():
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    p.add_argument("--results", required=True, help="results.csv of the sweep")
    p.add_argument("--axis", action="append", default=[], help="a swept axis (repeat)")
    p.add_argument("--divergence-speed-mps", type=float, required=True)
    p.add_argument("--out", required=True, help="directory for the figures and tables.md")
    p.add_argument("--title", default="", help="suffix of every figure's title")
    p.add_argument("--no-figures", action="store_true", help="write tables.md only")
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        rows = read_results(args.results, args.axis)
        controllers = controllers_in(rows)
        os.makedirs(args.out, exist_ok=True)
        written = []
        if not args.no_figures:
            for axis in args.axis:
                others = [a for a in args.axis if a != axis]
                # Results written before a metric existed lack its column.
                for metric in (m for m in METRICS if m in rows[0]):
                    plot_metric(rows, axis, others, metric, controllers, args.out, args.title,
                                written)
                plot_stability(rows, axis, others, controllers, args.out, args.title, written)
        with open(os.path.join(args.out, "tables.md"), "w", encoding="utf-8") as f:
            f.write(markdown_tables(rows, args.axis, controllers, args.divergence_speed_mps))
    except SweepError as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        print(f"{PROG}: {err.filename or args.out}: cannot write ({err.strerror})",
              file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
