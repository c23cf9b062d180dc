#!/usr/bin/python3
"""Draw the paper's figures (Richert, Macnab & Pieper, Figs. 3-6) from simulation traces.

Used by `ffteleop sim --plot DIR` and by the reproduction report. Each --trace is one
controller's CSV (header on line 1, SI units, at least the columns in REQUIRED_COLUMNS);
all traces are overlaid on every time plot. Axes are in millimetres and millinewtons,
as in the paper, because the scenario's signals are a few mm/s and a few mN.

Runs with Debian's /usr/bin/python3 (matplotlib + numpy), no display needed.
"""

import argparse
import csv
import os
import sys
import warnings
from collections import namedtuple

import numpy as np

import matplotlib

matplotlib.use("Agg")  # headless: the simulator and CI have no display
import matplotlib.pyplot as plt  # noqa: E402  (must follow matplotlib.use)
from matplotlib.transforms import blended_transform_factory  # noqa: E402

PROG = "plot_figures.py"

REQUIRED_COLUMNS = ("t_s", "x_m", "xdot_mps", "fm_n", "fc_n", "fd_n", "fh_n")

# Known controller labels get the names the paper's legends use.
DISPLAY_NAMES = {
    "direct": "direct force (A)",
    "backstepping": "backstepping w/o TF (B)",
    "tuning": "tuning functions (C)",
}
# Fixed colours and line styles per controller, so a controller looks the same in every
# figure and every report; B is dashed so it stays visible where it overlaps A or C.
KNOWN_STYLES = {
    "direct": ("#1f77b4", "-"),
    "backstepping": ("#d62728", "--"),
    "tuning": ("#2ca02c", "-"),
}
OTHER_COLOURS = ("#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#7f7f7f")
OTHER_LINESTYLES = ("-", "--", "-.", ":")

FIG_SIZE_IN = (6.4, 3.6)          # one-column paper figure
FIG_SIZE_TWO_PANEL_IN = (6.4, 5.0)
DPI = 120

MM_PER_M = 1e3
MN_PER_N = 1e3

PUNCTURE_WINDOW_S = (-4.0, 4.0)   # zoom around the earliest puncture
CONTACT_WINDOW_S = (-1.0, 15.0)   # zoom around the earliest contact

# A trace whose peak exceeds this multiple of the typical trace's peak is drawn but left
# off the y-scale (and says so in the legend); otherwise one unstable run would squash
# the others into a flat line.
OFF_SCALE_RATIO = 20.0
Y_MARGIN = 0.08

# Legend placement: candidate spots inside the axes, in order of preference, and how
# much data a legend may hide (as a fraction of all samples) before it moves outside.
LEGEND_CANDIDATES = ("upper right", "upper left", "lower right", "lower left",
                     "center right", "upper center", "lower center", "center left")
LEGEND_TOLERATED_FRACTION = 0.001
LEGEND_PAD = 0.01  # axes fraction of clearance around the legend box


# One plotted quantity: CSV column, SI-to-display factor, display unit, axis label, and
# an optional horizontal reference line (value in display units, legend text).
Signal = namedtuple("Signal", "column scale unit label reference", defaults=(None,))


class TraceError(Exception):
    """A trace file cannot be used; the message names the file and the reason."""


# ----------------------------------------------------------------------------- input


def parse_trace_arg(text):
    """argparse type for LABEL=PATH (split at the first '=', so paths may contain '=')."""
    label, sep, path = text.partition("=")
    if not sep or not label or not path:
        raise argparse.ArgumentTypeError(f"expected LABEL=PATH, got '{text}'")
    return label, path


def read_header(path):
    try:
        with open(path, newline="", encoding="utf-8") as stream:
            row = next(csv.reader(stream), None)
    except OSError as err:
        raise TraceError(f"{path}: cannot read ({err.strerror})") from err
    except UnicodeDecodeError as err:
        raise TraceError(f"{path}: not a text CSV ({err.reason})") from err
    if not row:
        raise TraceError(f"{path}: empty file (no header line)")
    return [name.strip() for name in row]


def read_trace(label, path):
    """Return {column: float array} for REQUIRED_COLUMNS, or raise TraceError."""
    if os.path.isdir(path):
        raise TraceError(f"{path}: is a directory, not a trace CSV (trace '{label}')")
    if not os.path.exists(path):
        raise TraceError(f"{path}: no such file (trace '{label}')")
    header = read_header(path)
    missing = [name for name in REQUIRED_COLUMNS if name not in header]
    if missing:
        raise TraceError(
            f"{path}: missing column{'s' if len(missing) > 1 else ''} "
            f"{', '.join(missing)} (header: {','.join(header)})"
        )
    # Select by name: the simulator may add columns or reorder them.
    indices = [header.index(name) for name in REQUIRED_COLUMNS]
    try:
        # np.loadtxt parses 'nan', 'inf' and '-nan' (what printf writes for a diverged run).
        # Its "input contained no data" warning is silenced: an empty trace is reported
        # below as the one-line error the caller expects.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=indices,
                              ndmin=2, dtype=float, encoding="utf-8")
    except OSError as err:
        raise TraceError(f"{path}: cannot read ({err.strerror or err})") from err
    except UnicodeDecodeError as err:
        raise TraceError(f"{path}: not a text CSV ({err.reason})") from err
    except (ValueError, IndexError) as err:
        reason = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise TraceError(f"{path}: unreadable data ({reason})") from err
    if data.shape[0] == 0:
        raise TraceError(f"{path}: no data rows")
    trace = {name: data[:, i] for i, name in enumerate(REQUIRED_COLUMNS)}
    if not np.isfinite(trace["t_s"]).any():
        raise TraceError(f"{path}: column t_s has no finite values")
    return trace


# ------------------------------------------------------------------------ analysis


def time_span(runs):
    """(first, last) finite time over all runs, never a zero-width interval."""
    start = min(float(np.nanmin(run["trace"]["t_s"])) for run in runs)
    end = max(float(np.nanmax(run["trace"]["t_s"])) for run in runs)
    return (start, end) if end > start else (start - 0.5, start + 0.5)


def first_crossing_time(t, x, threshold):
    """First t where x >= threshold (non-finite x never counts), or None."""
    with np.errstate(invalid="ignore"):
        hits = np.flatnonzero(np.isfinite(x) & (x >= threshold))
    return float(t[hits[0]]) if hits.size else None


def first_nonfinite_time(t, *columns):
    bad = np.zeros(t.shape, dtype=bool)
    for col in columns:
        bad |= ~np.isfinite(col)
    hits = np.flatnonzero(bad)
    return float(t[hits[0]]) if hits.size else None


def stiffness_profile(x_m, depth, k_base, k_quadratic, wall_position, wall_stiffness):
    """K(x) of the paper's Fig. 3 as specified in docs/model.md §1 and §7 #1-2."""
    k = np.zeros_like(x_m)
    tissue = (x_m >= 0.0) & (x_m < depth)
    k[tissue] = k_base + k_quadratic * (x_m[tissue] / depth) ** 2
    k[x_m >= wall_position] = wall_stiffness
    return k


# ---------------------------------------------------------------------- plot helpers


def style_for(label, index):
    if label in KNOWN_STYLES:
        return KNOWN_STYLES[label]
    return (OTHER_COLOURS[index % len(OTHER_COLOURS)],
            OTHER_LINESTYLES[(index // len(OTHER_COLOURS)) % len(OTHER_LINESTYLES)])


def display_name(label):
    return DISPLAY_NAMES.get(label, label)


def finite_peak(values):
    finite = values[np.isfinite(values)]
    return float(np.max(np.abs(finite))) if finite.size else None


def y_limits(series, extra_values=()):
    """Shared y-limits for several series, ignoring those far off the typical scale.

    Returns (low, high, off_scale) where off_scale[i] is True for series left out.
    """
    peaks = [finite_peak(s) for s in series]
    nonzero = sorted(p for p in peaks if p)
    # Lower median: with two traces the saner one sets the scale.
    reference = nonzero[(len(nonzero) - 1) // 2] if nonzero else None
    off_scale = [p is not None and reference is not None and p > OFF_SCALE_RATIO * reference
                 for p in peaks]
    pools = [s[np.isfinite(s)] for s, off in zip(series, off_scale) if not off]
    pools.append(np.asarray(extra_values, dtype=float))
    pooled = np.concatenate(pools) if pools else np.empty(0)
    if pooled.size == 0:
        return -1.0, 1.0, off_scale
    low, high = float(pooled.min()), float(pooled.max())
    span = high - low
    if span <= 0.0:
        span = max(abs(high), 1.0)
    return low - Y_MARGIN * span, high + Y_MARGIN * span, off_scale


def for_plotting(values, low, high):
    """NaN for non-finite samples (matplotlib breaks the line there), and clip far
    outliers so huge numbers cannot overflow the renderer; the axes still clip the view."""
    span = high - low
    out = np.where(np.isfinite(values), values, np.nan)
    return np.clip(out, low - 10.0 * span, high + 10.0 * span)


def free_legend_spot(ax, handles, curves):
    """The first spot inside ax where a legend of handles hides (almost) no data, or None.

    loc='best' is painfully slow with 60,000-point lines, and it settles for the least
    bad spot even when that covers the oscillations the figure is about; here each
    candidate's real box is tested against the samples (1 ms apart, so a line crossing
    the box always leaves samples in it).
    """
    renderer = ax.figure.canvas.get_renderer()
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    u_parts, v_parts = [], []
    for t, y in curves:
        ok = np.isfinite(y)
        u_parts.append((t[ok] - x0) / (x1 - x0))
        v_parts.append((y[ok] - y0) / (y1 - y0))
    u = np.concatenate(u_parts) if u_parts else np.empty(0)
    v = np.concatenate(v_parts) if v_parts else np.empty(0)
    tolerated = LEGEND_TOLERATED_FRACTION * u.size
    for loc in LEGEND_CANDIDATES:
        legend = ax.legend(handles=handles, loc=loc, fontsize=8, framealpha=0.9)
        box = legend.get_window_extent(renderer).transformed(ax.transAxes.inverted())
        legend.remove()
        covered = np.count_nonzero((u >= box.x0 - LEGEND_PAD) & (u <= box.x1 + LEGEND_PAD)
                                   & (v >= box.y0 - LEGEND_PAD) & (v <= box.y1 + LEGEND_PAD))
        if covered <= tolerated:
            return loc
    return None


def legend_above(ax, handles):
    """A legend in a row above the axes (constrained layout makes room for it)."""
    ncol = min(len(handles), 2 if sum(len(h.get_label()) for h in handles) > 80 else 4)
    ax.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 1.01), ncol=ncol,
              fontsize=8, frameon=False, borderaxespad=0.0)


def place_legend(axes_with_curves, handles):
    """One legend for the figure: inside the first axes that has room, else above the
    first axes. axes_with_curves: [(ax, curves)], in order of preference."""
    for ax, curves in axes_with_curves:
        loc = free_legend_spot(ax, handles, curves)
        if loc is not None:
            ax.legend(handles=handles, loc=loc, fontsize=8, framealpha=0.9)
            return
    legend_above(axes_with_curves[0][0], handles)


def mark_events(ax, runs):
    """Faint vertical lines at each trace's puncture and contact, in the trace's colour;
    the earliest of each is labelled once, at the top of the axes."""
    top = blended_transform_factory(ax.transData, ax.transAxes)
    x0, x1 = ax.get_xlim()
    for key, name in (("puncture_s", "puncture"), ("contact_s", "contact")):
        times = []
        for run in runs:
            t_event = run[key]
            if t_event is not None and x0 <= t_event <= x1:
                ax.axvline(t_event, color=run["colour"], linestyle=":", linewidth=0.9,
                           alpha=0.55, zorder=1)
                times.append(t_event)
        if times:
            ax.annotate(name, (min(times), 0.98), xycoords=top, xytext=(2, 0),
                        textcoords="offset points", fontsize=7.5, color="0.35",
                        ha="left", va="top")


def new_figure(two_panels=False):
    if two_panels:
        fig, axes = plt.subplots(2, 1, figsize=FIG_SIZE_TWO_PANEL_IN, sharex=True,
                                 constrained_layout=True)
        for ax in axes:
            ax.grid(True, alpha=0.3)
        return fig, axes
    fig, ax = plt.subplots(figsize=FIG_SIZE_IN, constrained_layout=True)
    ax.grid(True, alpha=0.3)
    return fig, ax


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    written.append(path)


def title(text, suffix):
    return f"{text} — {suffix}" if suffix else text


def plot_time_series(ax, runs, signal, window=None):
    """Overlay one Signal of every run on ax (optionally within a time window), with its
    reference as a thin dashed black line. Also labels the y axis.

    Returns (trace handles, reference handles, plotted curves).
    """
    clipped = []
    for run in runs:
        t = run["trace"]["t_s"]
        with np.errstate(over="ignore", invalid="ignore"):
            y = run["trace"][signal.column] * signal.scale
        if window is not None:
            keep = (t >= window[0]) & (t <= window[1])
            t, y = t[keep], y[keep]
        clipped.append((t, y))
    reference = signal.reference
    extra = [reference[0]] if reference else []
    low, high, off_scale = y_limits([y for _, y in clipped], extra)

    handles = []
    references = []
    curves = []
    for order, (run, (t, y), off) in enumerate(zip(runs, clipped, off_scale)):
        name = run["name"]
        notes = []
        if run["diverged_s"] is not None:
            notes.append(f"non-finite from t = {run['diverged_s']:.3f} s")
        if off:
            notes.append(f"off scale, peak {finite_peak(y):.3g} {signal.unit}")
        if notes:
            name = f"{name} ({'; '.join(notes)})"
        shown = for_plotting(y, low, high)
        # Later traces on top: the caller lists the proposed method last, as the paper does.
        line, = ax.plot(t, shown, color=run["colour"], linestyle=run["linestyle"],
                        linewidth=1.3, label=name, zorder=3 + order)
        handles.append(line)
        curves.append((t, shown))
    if reference:
        ref = ax.axhline(reference[0], color="black", linestyle=(0, (4, 3)),
                         linewidth=0.7, label=reference[1], zorder=2)
        references.append(ref)

    ax.set_ylim(low, high)
    if window is not None:
        ax.set_xlim(*window)
    else:
        ax.set_xlim(*time_span(runs))
    ax.axhline(0.0, color="0.6", linewidth=0.6, zorder=1)
    ax.set_ylabel(f"{signal.label} [{signal.unit}]")
    mark_events(ax, runs)
    return handles, references, curves


# -------------------------------------------------------------------------- figures


def fig_stiffness(args, out_dir, written):
    """Fig. 3: tissue stiffness on the left axis, the (1000x stiffer) wall on the right."""
    depth, wall = args.tissue_depth_m, args.wall_position_m
    x_max_mm = max(20.0, 1.33 * wall * MM_PER_M)
    x_m = np.linspace(0.0, x_max_mm / MM_PER_M, 4001)
    k = stiffness_profile(x_m, depth, args.tissue_k_base, args.tissue_k_quadratic,
                          wall, args.wall_stiffness)
    x_mm = x_m * MM_PER_M
    tissue_k = np.where(x_m < wall, k, np.nan)  # the wall belongs to the right-hand axis
    wall_k = np.where(x_m >= wall, k, np.nan)

    fig, ax = new_figure()
    ax_wall = ax.twinx()
    tissue_colour, wall_colour = "#8c564b", "#1f3b73"

    ax.axvspan(0.0, depth * MM_PER_M, color=tissue_colour, alpha=0.08, lw=0)
    ax.axvspan(wall * MM_PER_M, x_max_mm, color=wall_colour, alpha=0.08, lw=0)
    line_t, = ax.plot(x_mm, tissue_k, color=tissue_colour, linewidth=1.6,
                      label=f"tissue $K_t(x)$, $D_m$ = {args.tissue_damping:g} N·s/m")
    # The wall on its own axis with a vertical edge at contact, drawn as a step.
    line_w, = ax_wall.plot(np.r_[wall * MM_PER_M, x_mm[x_m >= wall]],
                           np.r_[0.0, wall_k[x_m >= wall]], color=wall_colour,
                           linewidth=1.6, linestyle="-",
                           label=f"solid surface, {args.wall_stiffness:g} N/m (right axis)")

    k_tissue_max = args.tissue_k_base + args.tissue_k_quadratic
    ax.set_xlim(0.0, x_max_mm)
    ax.set_ylim(0.0, 1.3 * max(k_tissue_max, 1e-9))
    ax_wall.set_ylim(0.0, 1.3 * max(args.wall_stiffness, 1e-9))
    ax.set_xlabel("tool position $x$ [mm]")
    ax.set_ylabel("tissue stiffness $K_t$ [N/m]", color=tissue_colour)
    ax_wall.set_ylabel("surface stiffness $K_w$ [N/m]", color=wall_colour)
    ax.tick_params(axis="y", colors=tissue_colour)
    ax_wall.tick_params(axis="y", colors=wall_colour)

    top = blended_transform_factory(ax.transData, ax.transAxes)
    for x_event, text in ((depth, f"puncture\n{depth * MM_PER_M:g} mm"),
                          (wall, f"wall\n{wall * MM_PER_M:g} mm")):
        ax.axvline(x_event * MM_PER_M, color="0.3", linestyle="--", linewidth=0.9)
        ax.annotate(text, (x_event * MM_PER_M, 0.97), xycoords=top, xytext=(3, 0),
                    textcoords="offset points", fontsize=8, ha="left", va="top",
                    color="0.25")
    for x_lo, x_hi, text in ((0.0, depth, "tissue"), (depth, wall, "air"),
                             (wall, x_max_mm / MM_PER_M, "solid")):
        ax.text(0.5 * (x_lo + x_hi) * MM_PER_M, 0.03, text, transform=top, fontsize=8,
                ha="center", va="bottom", color="0.4", style="italic")

    ax.legend(handles=[line_t, line_w], loc="center left", bbox_to_anchor=(0.0, 0.55),
              fontsize=8, framealpha=0.9)
    fig.suptitle(title("Environment stiffness profile (Fig. 3)", args.title_suffix),
                 fontsize=10)
    save(fig, out_dir, "fig3_stiffness.png", written)


def fig_full(runs, args, out_dir, written, *, name, signal, heading):
    """One signal over the whole run."""
    fig, ax = new_figure()
    handles, references, curves = plot_time_series(ax, runs, signal)
    ax.set_xlabel("time $t$ [s]")
    fig.suptitle(title(heading, args.title_suffix), fontsize=10)
    place_legend([(ax, curves)], handles + references)
    save(fig, out_dir, name, written)


def event_window(runs, key, offsets):
    """(window, note): the zoom window around the earliest event, or the whole run with
    a note when no trace reaches the event (the figure is still written, so the set of
    output files never depends on the data)."""
    times = [run[key] for run in runs if run[key] is not None]
    if times:
        t0 = min(times)
        return (t0 + offsets[0], t0 + offsets[1]), None
    return time_span(runs), f"no trace reaches the {key.split('_')[0]}"


def fig_zoom(runs, args, out_dir, written, *, name, key, offsets, panels, heading):
    """Two stacked panels sharing the time axis, zoomed on one event; both show the same
    traces, so one legend serves both."""
    window, note = event_window(runs, key, offsets)
    fig, axes = new_figure(two_panels=True)
    trace_handles, all_references, axes_with_curves = None, [], []
    for ax, signal in zip(axes, panels):
        handles, references, curves = plot_time_series(ax, runs, signal, window=window)
        trace_handles = trace_handles or handles
        all_references += references
        axes_with_curves.append((ax, curves))
    place_legend(axes_with_curves, trace_handles + all_references)
    axes[-1].set_xlabel("time $t$ [s]")
    full_heading = heading if note is None else f"{heading} ({note})"
    fig.suptitle(title(full_heading, args.title_suffix), fontsize=10)
    save(fig, out_dir, name, written)


def make_figures(runs, args, out_dir):
    written = []
    v_des_mm = args.desired_velocity_mps * MM_PER_M
    velocity = Signal("xdot_mps", MM_PER_M, "mm/s", r"velocity $\dot{x}$",
                      (v_des_mm, f"desired {v_des_mm:g} mm/s"))
    measured = Signal("fm_n", MN_PER_N, "mN", "measured force $F_m$")
    control = Signal("fc_n", MN_PER_N, "mN", "control force $F_c$")

    fig_stiffness(args, out_dir, written)
    fig_full(runs, args, out_dir, written, name="fig4_velocity.png", signal=velocity,
             heading="Velocity tracking (Fig. 4)")
    fig_full(runs, args, out_dir, written, name="fig5_measured_force.png",
             signal=measured, heading="Measured force (Fig. 5)")
    fig_full(runs, args, out_dir, written, name="fig6_control_force.png", signal=control,
             heading="Control force (Fig. 6)")
    # Around the puncture the velocity spike is caused by the tissue force vanishing,
    # so show the two together; around contact, the force and the tool's bounce.
    fig_zoom(runs, args, out_dir, written, name="fig4b_velocity_zoom.png",
             key="puncture_s", offsets=PUNCTURE_WINDOW_S, panels=(velocity, measured),
             heading="Puncture, zoomed")
    fig_zoom(runs, args, out_dir, written, name="fig5b_force_zoom.png",
             key="contact_s", offsets=CONTACT_WINDOW_S, panels=(measured, velocity),
             heading="Collision with the surface, zoomed")
    return written


# ----------------------------------------------------------------------------- main


def build_parser():
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Draw the paper's Figs. 3-6 (and two zooms) as PNGs from simulation "
                    "traces, one CSV per controller, overlaid.")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="output directory (created if missing)")
    parser.add_argument("--trace", action="append", required=True, type=parse_trace_arg,
                        metavar="LABEL=PATH",
                        help="a controller's trace CSV; repeat for each controller "
                             "(labels direct, backstepping, tuning get the paper's names)")
    parser.add_argument("--title-suffix", default="", metavar="TEXT",
                        help="appended to every figure title, e.g. the configuration name")
    parser.add_argument("--tissue-depth-m", type=float, metavar="m", default=0.0075,
                        help="puncture depth [m] (default %(default)s)")
    parser.add_argument("--tissue-k-base", type=float, metavar="N/m", default=0.05,
                        help="tissue stiffness at x = 0 [N/m] (default %(default)s)")
    parser.add_argument("--tissue-k-quadratic", type=float, metavar="N/m", default=0.20,
                        help="quadratic stiffening coefficient [N/m] (default %(default)s)")
    parser.add_argument("--wall-position-m", type=float, metavar="m", default=0.015,
                        help="solid surface position [m] (default %(default)s)")
    parser.add_argument("--wall-stiffness", type=float, metavar="N/m", default=150.0,
                        help="solid surface stiffness [N/m] (default %(default)s)")
    parser.add_argument("--tissue-damping", type=float, metavar="N·s/m", default=0.5,
                        help="tissue damping Dm [N·s/m], shown on Fig. 3 (default %(default)s)")
    parser.add_argument("--desired-velocity-mps", type=float, metavar="m/s",
                        default=0.001, help="operator's desired velocity [m/s] (default %(default)s)")
    return parser


def check_geometry(args):
    if not args.tissue_depth_m > 0.0:
        return "--tissue-depth-m must be positive"
    if not args.wall_position_m >= args.tissue_depth_m:
        return "--wall-position-m must not be less than --tissue-depth-m"
    return None


def main(argv=None):
    args = build_parser().parse_args(argv)
    problem = check_geometry(args)
    if problem:
        print(f"{PROG}: {problem}", file=sys.stderr)
        return 2

    runs = []
    try:
        for index, (label, path) in enumerate(args.trace):
            trace = read_trace(label, path)
            colour, linestyle = style_for(label, index)
            t = trace["t_s"]
            runs.append({
                "label": label,
                "name": display_name(label),
                "trace": trace,
                "colour": colour,
                "linestyle": linestyle,
                "puncture_s": first_crossing_time(t, trace["x_m"], args.tissue_depth_m),
                "contact_s": first_crossing_time(t, trace["x_m"], args.wall_position_m),
                "diverged_s": first_nonfinite_time(t, *trace.values()),
            })
    except TraceError as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 1

    try:
        os.makedirs(args.out, exist_ok=True)
        written = make_figures(runs, args, args.out)
    except OSError as err:
        print(f"{PROG}: {err.filename or args.out}: cannot write ({err.strerror})",
              file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
