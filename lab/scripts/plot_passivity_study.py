#!/usr/bin/python3
"""Figures and computed tables of the passivity study (docs/passivity-study.md).

Reads the results.csv of the study's offline sweeps (deploy/experiments/
passivity-*.pbtxt) and the `ffteleop sim --trace` CSVs of the paper scenario at
0.2 s round trip, and writes
  OUT/passivity-stability.png   maximum stable round trip per controller x layer
  OUT/passivity-transparency.png  force error, drift, energy, rise time, impact
                                  force and max |velocity| against round trip
  OUT/passivity-traces-CTRL.png   x, v, Fm at 0.2 s round trip, each layer
and prints markdown (every number computed from the files): the stability
table, the transparency at chosen round trips, the best layer per controller
and metric at each round trip, the jitter and loss summaries and the wave
impedance / cutoff scan. "Stable" is the sweep's own `diverged` column
(|velocity| above the experiment's divergence_speed_mps, or non-finite).

Usage (the commands of docs/passivity-study.md):
  plot_passivity_study.py --delay out/study/passivity-delay/results.csv \
      [--jitter .../results.csv] [--loss .../results.csv] [--wave-b .../results.csv] \
      [--trace METHOD:CONTROLLER:FILE.csv ...] --out docs/figures > study.md
"""

import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_figures as pf  # noqa: E402  (Agg backend, shared controller styles)

import matplotlib.pyplot as plt  # noqa: E402

PROG = "plot_passivity_study.py"
METHODS = ("none", "tdpa", "wave")
METHOD_STYLE = {"none": ("#7f7f7f", "-"), "tdpa": ("#1f77b4", "-"), "wave": ("#d62728", "--")}
RTT = "round_trip_delay_s"

# column -> (label, scale, unit)
TRANSPARENCY = {
    "force_error_rms_n": ("RMS force error Fm - Fd", 1e3, "mN"),
    "max_abs_position_drift_m": ("max |position drift|", 1e3, "mm"),
    "dissipated_energy_j": ("energy dissipated by the layer", 1e6, "µJ"),
    "rise_time_s": ("rise time", 1.0, "s"),
    "impact_force_n": ("impact force", 1e3, "mN"),
    "max_abs_velocity_mps": ("max |velocity|", 1e3, "mm/s"),
}
# Lower is better for each; the energy a layer burns is its price, not a contest.
CONTEST = ("force_error_rms_n", "max_abs_position_drift_m", "rise_time_s", "impact_force_n",
           "max_abs_velocity_mps")


def md_cell(text):
    """`text` inside a markdown table cell (a '|' would end the cell)."""
    return text.replace("|", "\\|")


def number(text):
    try:
        return float(text) if text != "" else math.nan
    except ValueError:
        return math.nan


def read(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["_diverged"] = r["diverged"] == "true"
        r["_method"] = r["passivity.method"]
    return rows


def controllers_in(rows):
    out = []
    for r in rows:
        if r["controller"] not in out:
            out.append(r["controller"])
    return out


def g(value, digits=3):
    if value is None or not math.isfinite(value):
        return "—"
    return f"{value:.{digits}g}"


def stability(rows, controller, method):
    """(last stable round trip before the first diverged one, first diverged,
    stable runs past the first diverged one)."""
    pts = sorted((r for r in rows if r["controller"] == controller and r["_method"] == method),
                 key=lambda r: number(r[RTT]))
    last, first_bad = None, None
    for r in pts:
        if r["_diverged"]:
            first_bad = number(r[RTT])
            break
        last = number(r[RTT])
    later_stable = [number(r[RTT]) for r in pts
                    if first_bad is not None and number(r[RTT]) > first_bad and not r["_diverged"]]
    return last, first_bad, later_stable, number(pts[-1][RTT]) if pts else None


def stability_md(rows, controllers):
    out = ["| controller | " + " | ".join(f"`{m}`" for m in METHODS) + " |",
           "|---|" + "---|" * len(METHODS)]
    for c in controllers:
        cells = []
        for m in METHODS:
            last, bad, later, top = stability(rows, c, m)
            if bad is None:
                cells.append(f"≥ {g(top)} s (none diverged)")
            else:
                cell = f"{g(last)} s (diverged at {g(bad)} s)"
                if later:
                    cell += f"; stable again at {', '.join(g(v) for v in later)} s"
                cells.append(cell)
        out.append(f"| {pf.display_name(c)} | " + " | ".join(cells) + " |")
    return out


def at(rows, controller, method, rtt):
    for r in rows:
        if (r["controller"] == controller and r["_method"] == method
                and math.isclose(number(r[RTT]), rtt, abs_tol=1e-9)):
            return r
    return None


def transparency_md(rows, controllers, rtt):
    cols = list(TRANSPARENCY)
    out = [f"| controller | layer | stable | "
           + " | ".join(md_cell(f"{TRANSPARENCY[k][0]} [{TRANSPARENCY[k][2]}]") for k in cols)
           + " |",
           "|---|---|---|" + "---|" * len(cols)]
    for c in controllers:
        for m in METHODS:
            r = at(rows, c, m, rtt)
            if r is None:
                continue
            cells = [g(number(r[k]) * TRANSPARENCY[k][1]) for k in cols]
            if r["rise_time_s"] == "":
                cells[cols.index("rise_time_s")] = "not reached"
            out.append(f"| {pf.display_name(c)} | `{m}` | {'no' if r['_diverged'] else 'yes'} | "
                       + " | ".join(cells) + " |")
    return out


def best_layer_md(rows, controllers):
    """Per controller: at each round trip, the layer with the lowest value of
    each contest metric among that controller's stable runs."""
    rtts = sorted({number(r[RTT]) for r in rows})
    out = []
    for c in controllers:
        out += [f"**{pf.display_name(c)}**", "",
                "| round trip [s] | stable layers | "
                + " | ".join(md_cell(TRANSPARENCY[k][0]) for k in CONTEST) + " |",
                "|---|---|" + "---|" * len(CONTEST)]
        wins = {m: 0 for m in METHODS}
        for t in rtts:
            here = [r for r in (at(rows, c, m, t) for m in METHODS) if r is not None]
            ok = [r for r in here if not r["_diverged"]]
            cells = [g(t), ", ".join(r["_method"] for r in ok) or "none"]
            for k in CONTEST:
                cand = [r for r in ok if math.isfinite(number(r[k]))]
                if not cand:
                    cells.append("—")
                    continue
                best = min(number(r[k]) for r in cand)
                won = [r["_method"] for r in cand if number(r[k]) <= best * (1 + 1e-9) + 1e-15]
                for m in won:
                    wins[m] += 1
                cells.append(f"`{'`, `'.join(won)}` {g(best * TRANSPARENCY[k][1])}")
            out.append("| " + " | ".join(cells) + " |")
        out += ["", "Wins (cells above): "
                + ", ".join(f"`{m}` {wins[m]}" for m in METHODS) + ".", ""]
    return out


def impairment_md(rows, axis, unit, group=None):
    """Stable runs per controller x layer (x `group`, an axis of words such as
    the reorder policy), the largest max |velocity|, and the runs in which the
    slave never moved (max |velocity| 0: its safety path held it throughout)."""
    controllers = controllers_in(rows)
    one_ways = sorted({number(r["one_way_ms"]) for r in rows})
    groups = []
    for r in rows:
        if group and r[group] not in groups:
            groups.append(r[group])
    values = sorted({number(r[axis]) for r in rows})
    out = [f"{axis}: {', '.join(g(v) for v in values)} {unit} each way. Each cell: stable runs "
           "of the controller and layer, the largest max \\|velocity\\| among them [mm/s], the values "
           "at which it diverged, and those at which the slave never moved.", "",
           "| round trip | " + (f"{group} | " if group else "") + "controller | "
           + " | ".join(f"`{m}`" for m in METHODS) + " |",
           "|---|" + ("---|" if group else "") + "---|" + "---|" * len(METHODS)]
    for ow in one_ways:
        for grp in groups or [None]:
            for c in controllers:
                cells = []
                for m in METHODS:
                    pts = [r for r in rows if r["controller"] == c and r["_method"] == m
                           and number(r["one_way_ms"]) == ow and (grp is None or r[group] == grp)]
                    if not pts:
                        cells.append("—")
                        continue
                    stable = sum(1 for r in pts if not r["_diverged"])
                    bad = sorted(number(r[axis]) for r in pts if r["_diverged"])
                    still = sorted(number(r[axis]) for r in pts
                                   if number(r["max_abs_velocity_mps"]) == 0.0)
                    worst = max(number(r["max_abs_velocity_mps"]) for r in pts) * 1e3
                    cell = f"{stable}/{len(pts)} (max {g(worst)})"
                    if bad:
                        cell += f"; diverged at {', '.join(g(b) for b in bad)} {unit}"
                    if still:
                        cell += f"; never moved at {', '.join(g(b) for b in still)} {unit}"
                    cells.append(cell)
                out.append(f"| {g(2 * ow / 1e3)} s | " + (f"`{grp}` | " if group else "")
                           + f"{pf.display_name(c)} | " + " | ".join(cells) + " |")
    return out


def wave_b_md(rows):
    """Per round trip and controller: the (b, cutoff) with the lowest RMS force
    error among stable runs, against the default (b 0.3, 2 Hz)."""
    out = ["| round trip [s] | controller | default b 0.3 N·s/m, 2 Hz: RMS force error [mN], "
           "max drift [mm], rise time [s] | lowest force error: b [N·s/m], cutoff [Hz] | its RMS "
           "force error [mN], max drift [mm], rise time [s] | unfiltered (0 Hz) at b 0.3: "
           "max \\|v\\| [mm/s] |", "|---|---|---|---|---|---|"]
    for t in sorted({number(r[RTT]) for r in rows}):
        for c in controllers_in(rows):
            pts = [r for r in rows if r["controller"] == c and number(r[RTT]) == t]
            ok = [r for r in pts if not r["_diverged"]]

            def find(b, fc):
                for r in pts:
                    if (math.isclose(number(r["impedance_n_s_per_m"]), b)
                            and math.isclose(number(r["filter_cutoff_hz"]), fc, abs_tol=1e-12)):
                        return r
                return None
            d = find(0.3, 2.0)
            raw = find(0.3, 0.0)
            best = min(ok, key=lambda r: number(r["force_error_rms_n"])) if ok else None
            cells = [g(t), pf.display_name(c)]
            def rise(r):
                return "not reached" if r["rise_time_s"] == "" else g(number(r["rise_time_s"]))
            cells.append("—" if d is None else
                         f"{g(number(d['force_error_rms_n']) * 1e3)}, "
                         f"{g(number(d['max_abs_position_drift_m']) * 1e3)}, {rise(d)}"
                         + (" (diverged)" if d["_diverged"] else ""))
            cells.append("—" if best is None else
                         f"{g(number(best['impedance_n_s_per_m']))}, "
                         f"{g(number(best['filter_cutoff_hz']))}")
            cells.append("—" if best is None else
                         f"{g(number(best['force_error_rms_n']) * 1e3)}, "
                         f"{g(number(best['max_abs_position_drift_m']) * 1e3)}, {rise(best)}")
            cells.append("—" if raw is None else
                         g(number(raw["max_abs_velocity_mps"]) * 1e3)
                         + (" (diverged)" if raw["_diverged"] else ""))
            out.append("| " + " | ".join(cells) + " |")
    stable = sum(1 for r in rows if not r["_diverged"])
    out += ["", f"{stable} of {len(rows)} runs of the scan stayed stable.", "",
            "Every (b, cutoff) over all its runs (each controller at each round trip): stable "
            "runs; the worst RMS force error, max drift and impact force among them; runs that "
            "reached v_des (rise time).", "",
            "| b [N·s/m] | cutoff [Hz] | stable | worst RMS force error [mN] | worst max drift [mm] "
            "| worst impact force [mN] | rise reached |", "|---|---|---|---|---|---|---|"]
    combos = sorted({(number(r["impedance_n_s_per_m"]), number(r["filter_cutoff_hz"]))
                     for r in rows})
    for b, fc in combos:
        pts = [r for r in rows if number(r["impedance_n_s_per_m"]) == b
               and number(r["filter_cutoff_hz"]) == fc]
        ok = [r for r in pts if not r["_diverged"]]

        def worst(key, scale):
            vals = [number(r[key]) for r in ok if math.isfinite(number(r[key]))]
            return g(max(vals) * scale) if vals else "—"
        reached = sum(1 for r in pts if r["rise_time_s"] != "")
        mark = " (default)" if math.isclose(b, 0.3) and math.isclose(fc, 2.0) else ""
        out.append(f"| {g(b)}{mark} | {g(fc)} | {len(ok)}/{len(pts)} | "
                   f"{worst('force_error_rms_n', 1e3)} | {worst('max_abs_position_drift_m', 1e3)} | "
                   f"{worst('impact_force_n', 1e3)} | {reached}/{len(pts)} |")
    return out


def figure_stability(rows, controllers, out_dir, written):
    fig, ax = plt.subplots(figsize=(7.0, 3.4))
    width = 0.26
    top = max(number(r[RTT]) for r in rows)
    for i, m in enumerate(METHODS):
        xs, ys = [], []
        for j, c in enumerate(controllers):
            last, bad, _, _ = stability(rows, c, m)
            xs.append(j + (i - 1) * width)
            ys.append(last if last is not None else 0.0)
            ax.text(xs[-1], ys[-1] + 0.015, ("≥" if bad is None else "") + g(ys[-1]),
                    ha="center", va="bottom", fontsize=7)
        ax.bar(xs, ys, width=width * 0.95, color=METHOD_STYLE[m][0], label=m)
    ax.set_xticks(range(len(controllers)))
    ax.set_xticklabels([pf.display_name(c) for c in controllers], fontsize=8)
    ax.set_ylabel("max stable round trip [s]")
    ax.set_ylim(0, top * 1.15)
    ax.set_title(f"Stability boundary (|velocity| ≤ divergence speed), swept to {g(top)} s",
                 fontsize=9)
    ax.legend(fontsize=8, title="layer", title_fontsize=8, loc="upper left")
    fig.tight_layout()
    pf.save(fig, out_dir, "passivity-stability.png", written)


def figure_transparency(rows, controllers, out_dir, written):
    fig, axes = plt.subplots(2, 3, figsize=(11.0, 6.2))
    for ax, key in zip(axes.flat, TRANSPARENCY):
        label, scale, unit = TRANSPARENCY[key]
        for c_index, c in enumerate(controllers):
            colour_c, _ = pf.style_for(c, c_index)
            markers = "os^"
            for m in METHODS:
                pts = sorted((r for r in rows if r["controller"] == c and r["_method"] == m),
                             key=lambda r: number(r[RTT]))
                x = [number(r[RTT]) for r in pts]
                y = [number(r[key]) * scale if not r["_diverged"] else math.nan for r in pts]
                ax.plot(x, y, color=METHOD_STYLE[m][0], linestyle=["-", "--", ":"][c_index % 3],
                        marker=markers[c_index % 3], markersize=3, linewidth=1.1,
                        label=f"{pf.display_name(c)}, {m}")
        ax.set_title(f"{label} [{unit}]", fontsize=9)
        ax.set_xlabel("round trip [s]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes.flat[0].legend(fontsize=6, ncol=1, loc="upper left")
    fig.suptitle("Transparency against delay (diverged runs left out); colour: layer "
                 "(grey none, blue tdpa, red wave), line: controller", fontsize=9)
    fig.tight_layout()
    pf.save(fig, out_dir, "passivity-transparency.png", written)


def read_trace(path):
    t, x, v, fm = [], [], [], []
    with open(path, newline="", encoding="utf-8") as f:
        for i, r in enumerate(csv.DictReader(f)):
            if i % 10:
                continue  # 100 Hz is plenty for a 60 s figure
            t.append(float(r["t_s"]))
            x.append(float(r["x_m"]) * 1e3)
            v.append(float(r["xdot_mps"]) * 1e3)
            fm.append(float(r["fm_n"]) * 1e3)
    return t, x, v, fm


def figure_traces(traces, out_dir, written):
    by_controller = {}
    for method, controller, path in traces:
        by_controller.setdefault(controller, []).append((method, path))
    for controller, items in by_controller.items():
        fig, axes = plt.subplots(3, 1, figsize=(8.0, 7.0), sharex=True)
        for method, path in items:
            t, x, v, fm = read_trace(path)
            colour, style = METHOD_STYLE.get(method, ("k", "-"))
            for ax, y in zip(axes, (x, v, fm)):
                ax.plot(t, y, color=colour, linestyle=style, linewidth=1.0, label=method)
        for ax, name in zip(axes, ("position x [mm]", "velocity ẋ [mm/s]", "measured force Fm [mN]")):
            ax.set_ylabel(name, fontsize=8)
            ax.tick_params(labelsize=7)
        axes[0].legend(fontsize=8, title="layer", title_fontsize=8)
        axes[-1].set_xlabel("t [s]", fontsize=8)
        fig.suptitle(f"The paper scenario at 0.2 s round trip, {pf.display_name(controller)}",
                     fontsize=9)
        fig.tight_layout()
        pf.save(fig, out_dir, f"passivity-traces-{controller}.png", written)


def main(argv=None):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    p.add_argument("--delay", required=True, help="results.csv of passivity-delay")
    p.add_argument("--jitter", help="results.csv of passivity-jitter")
    p.add_argument("--loss", help="results.csv of passivity-loss")
    p.add_argument("--wave-b", help="results.csv of passivity-wave-b")
    p.add_argument("--trace", action="append", default=[], help="METHOD:CONTROLLER:FILE.csv")
    p.add_argument("--at", type=float, action="append", default=[],
                   help="round trips of the transparency tables (default 0.2 and 0.6)")
    p.add_argument("--out", required=True, help="directory for the figures")
    args = p.parse_args(argv)
    written = []
    try:
        rows = read(args.delay)
        controllers = controllers_in(rows)
        os.makedirs(args.out, exist_ok=True)
        md = ["### Maximum stable round trip", "",
              "The largest swept round trip before the first diverged one (grid "
              f"{g(min(number(r[RTT]) for r in rows))}–{g(max(number(r[RTT]) for r in rows))} s).",
              ""] + stability_md(rows, controllers) + [""]
        for t in args.at or [0.2, 0.6]:
            md += [f"### Transparency at {g(t)} s round trip", ""]
            md += transparency_md(rows, controllers, t) + [""]
        md += ["### Best layer per controller and metric", "",
               "Lowest value among the controller's stable runs at that round trip (ties: "
               "each named).", ""] + best_layer_md(rows, controllers)
        if args.jitter:
            jr = read(args.jitter)
            md += ["### Jitter", ""] + impairment_md(
                jr, "jitter_ms", "ms", "reorder" if "reorder" in jr[0] else None) + [""]
        if args.loss:
            md += ["### Loss", ""] + impairment_md(read(args.loss), "loss_pct", "%") + [""]
        if args.wave_b:
            wb = read(args.wave_b)
            md += ["### Wave impedance b and wave low-pass cutoff", ""] + wave_b_md(wb) + [""]
        figure_stability(rows, controllers, args.out, written)
        figure_transparency(rows, controllers, args.out, written)
        traces = []
        for spec in args.trace:
            method, controller, path = spec.split(":", 2)
            traces.append((method, controller, path))
        if traces:
            figure_traces(traces, args.out, written)
    except (OSError, KeyError, ValueError) as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 1
    print("\n".join(md))
    for w in written:
        print(f"figure: {w}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
