#!/usr/bin/python3
"""Renders an accelcal report document (JSON, lib/report/report_document.hpp, docs/report.md)
into one self-contained HTML file: inline SVG figures drawn by matplotlib, no scripts, no
external fonts or files, a print style for A4/Letter.

Usage: render_report.py DOCUMENT.json OUTPUT.html

All numbers come from the document (computed in C++ beside the solver); this file only draws
and lays out. Called by `accelcal report` and `accelctl report`, which write OUTPUT atomically.
"""

import html
import io
import json
import math
import multiprocessing
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("svg")
import matplotlib.pyplot as plt  # noqa: E402

# Text as paths: the SVG needs no font on the reader's machine and looks the same everywhere.
plt.rcParams.update({
    "svg.fonttype": "none",
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "figure.dpi": 100,
})

ACCEPTED = "#1f5fa8"
REJECTED = "#c62828"
NEXT = "#f2a900"
BEFORE = "#9e9e9e"


def esc(value):
    return html.escape(str(value), quote=True)


def fmt(value, digits=3, sign=False):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:+.{digits}f}" if sign else f"{value:.{digits}f}"


def sig(value, digits=6):
    """A number with `digits` significant digits (the gyro's matrix in raw units is ~2e-4)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}g}"


def direction(v):
    return "(" + ", ".join(f"{c:+.3f}" for c in v) + ")"


def svg_of(fig, name):
    """The figure as inline SVG, marked so a test (and a reader's tools) can find it."""
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    plt.close(fig)
    text = buf.getvalue()
    text = text[text.index("<svg"):]
    return text.replace("<svg", f'<svg class="figure" data-figure="{esc(name)}" role="img"', 1)


# Lambert azimuthal equal-area projection of each hemisphere onto a unit disc: equal areas on
# the sphere stay equal on paper, so the coverage is judged by eye without distortion. Both
# discs are seen from above the sensor's +z (x right, y up); the lower one through the sensor.
def project(v):
    x, y, z = (float(c) for c in np.asarray(v) / (np.linalg.norm(v) or 1.0))
    k = math.sqrt(1.0 / (1.0 + abs(z)))
    return x * k, y * k, z >= 0.0


def project_grid(x, y, z):
    """project() for arrays of unit vectors (the error map's grid)."""
    k = np.sqrt(1.0 / (1.0 + np.abs(z)))
    return x * k, y * k


RING = np.linspace(0.0, 2.0 * math.pi, 121)


def disc_axes(ax, title):
    ax.set_aspect("equal")
    ax.set_xlim(-1.18, 1.18)
    ax.set_ylim(-1.18, 1.18)
    ax.axis("off")
    ax.set_title(title)
    # Rings as polylines, not Circle patches: a Bezier patch costs matplotlib far more to lay out.
    for elevation in (0, 30, 60):
        r = math.sqrt(1.0 - math.sin(math.radians(elevation)))
        ax.plot(r * np.cos(RING), r * np.sin(RING), lw=0.8 if elevation == 0 else 0.4,
                color="#444" if elevation == 0 else "#bbb", zorder=1)
        if elevation:
            ax.text(r * 0.707, r * 0.707, f"{elevation}°", fontsize=6, color="#999")
    for a in range(0, 180, 45):
        c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
        ax.plot([-c, c], [-s, s], color="#ddd", lw=0.4, zorder=1)
    for label, (x, y) in (("+x", (1.09, 0)), ("−x", (-1.09, 0)), ("+y", (0, 1.09)),
                          ("−y", (0, -1.09))):
        ax.text(x, y, label, ha="center", va="center", fontsize=8, color="#444")


def hemisphere_titles():
    return ("upper hemisphere (z up), centre +z", "lower hemisphere (z down), centre −z")


def figure_orientations(doc):
    holds = doc["holds"]
    nb = doc.get("next_best")
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 3.9))
    fig.subplots_adjust(left=0.01, right=0.99, top=0.93, bottom=0.1, wspace=0.04)
    max_samples = max(h["samples"] for h in holds)
    for ax, title, upper in zip(axes, hemisphere_titles(), (True, False)):
        disc_axes(ax, title)
        # One scatter per kind (not per hold): every artist costs matplotlib a layout pass.
        for rejected in (False, True):
            pts = [(project(h["up"]), h) for h in holds if h["rejected"] == rejected]
            pts = [(p, h) for p, h in pts if p[2] == upper]
            if not pts:
                continue
            xs = [p[0] for p, _ in pts]
            ys = [p[1] for p, _ in pts]
            sizes = [30 + 250 * h["samples"] / max_samples for _, h in pts]
            if rejected:
                ax.scatter(xs, ys, s=sizes, marker="X", color=REJECTED, edgecolor="white",
                           linewidth=0.6, zorder=4)
            else:
                ax.scatter(xs, ys, s=sizes, color=ACCEPTED, alpha=0.75, edgecolor="white",
                           linewidth=0.6, zorder=3)
            for (x, y, _), h in pts:
                ax.text(x + 0.04, y + 0.03, str(h["index"]), fontsize=7, color="#222", zorder=5)
        if nb:
            x, y, is_upper = project(nb["up"])
            if is_upper == upper:
                ax.scatter([x], [y], s=260, marker="*", color=NEXT, edgecolor="#6d4c00",
                           linewidth=0.8, zorder=6)
                ax.text(x + 0.06, y - 0.1, "next", fontsize=8, color="#6d4c00", weight="bold",
                        zorder=6)
    handles = [
        plt.Line2D([], [], marker="o", ls="", color=ACCEPTED, alpha=0.75, ms=8,
                   label="accepted hold (area ∝ samples)"),
        plt.Line2D([], [], marker="X", ls="", color=REJECTED, ms=8, label="rejected hold"),
    ]
    if nb:
        handles.append(plt.Line2D([], [], marker="*", ls="", color=NEXT, mec="#6d4c00", ms=12,
                                  label="next-best direction"))
    fig.legend(handles=handles, loc="lower center", ncol=3, frameon=False, fontsize=8,
               bbox_to_anchor=(0.5, 0.0))
    return svg_of(fig, "orientations")


def figure_error_map(doc):
    em = doc["error_map"]
    lat, lon, mg = em["lat_deg"], em["lon_deg"], em["mg"]
    vmax = max(max(row) for row in mg)
    vmin = min(min(row) for row in mg)
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 3.6))
    fig.subplots_adjust(left=0.0, right=0.86, top=0.93, bottom=0.02, wspace=0.04)
    cax = fig.add_axes((0.89, 0.12, 0.018, 0.72))
    mesh = lines = None
    for ax, title, upper in zip(axes, hemisphere_titles(), (True, False)):
        disc_axes(ax, title)
        rows = [i for i, la in enumerate(lat) if (la >= 0 if upper else la <= 0)]
        phi = np.radians(np.asarray(lat, dtype=float)[rows])[:, None]
        lam = np.radians(np.asarray(lon, dtype=float))[None, :]
        xs, ys = project_grid(np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam),
                              np.sin(phi) + 0.0 * lam)
        cs = np.asarray(mg, dtype=float)[rows]
        mesh = ax.pcolormesh(xs, ys, cs, shading="gouraud", cmap="magma_r", vmin=vmin, vmax=vmax,
                             rasterized=True, zorder=0)
        levels = nice_levels(vmin, vmax)
        if levels:
            lines = ax.contour(xs, ys, cs, levels=levels, colors="white", linewidths=0.6,
                               zorder=2)
        pts = [(project(h["up"]), h["rejected"]) for h in doc["holds"]]
        pts = [(p, r) for p, r in pts if p[2] == upper]
        if pts:
            ax.scatter([p[0] for p, _ in pts], [p[1] for p, _ in pts], s=10,
                       color=[REJECTED if r else "white" for _, r in pts], edgecolor="#222",
                       linewidth=0.5, zorder=3)
        nb = doc.get("next_best")
        if nb:
            x, y, is_upper = project(nb["up"])
            if is_upper == upper:
                ax.scatter([x], [y], s=200, marker="*", color=NEXT, edgecolor="#6d4c00",
                           linewidth=0.8, zorder=4)
    bar = fig.colorbar(mesh, cax=cax)
    bar.set_label("predicted error, mg")
    if lines is not None:
        bar.add_lines(lines)
    return svg_of(fig, "error-map")


def nice_levels(vmin, vmax):
    if not (vmax > vmin > 0 or vmax > vmin):
        return []
    span = vmax - vmin
    step = 10 ** math.floor(math.log10(span / 4))
    for m in (1, 2, 2.5, 5, 10):
        if span / (m * step) <= 6:
            step *= m
            break
    first = math.ceil(vmin / step) * step
    levels = []
    v = first
    while v < vmax:
        if v > vmin:
            levels.append(round(v, 12))
        v += step
    return levels


def figure_residuals(doc):
    holds = doc["holds"]
    idx = [h["index"] for h in holds]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.6, 4.6), sharex=True,
                                      gridspec_kw={"height_ratios": [1, 1.3]})
    fig.subplots_adjust(left=0.1, right=0.9, top=0.93, bottom=0.17, hspace=0.12)
    before = [h["before_mg"] for h in holds]
    # Bars and bands as line collections, one artist each (not a patch per hold), as wide as
    # 60 % of a hold's slot.
    width_pt = min(9.0, 0.6 * 6.8 * 72 / max(len(holds), 1))
    top.vlines(idx, 0, before, color=[REJECTED if h["rejected"] else BEFORE for h in holds],
               lw=width_pt)
    top.axhline(0, color="#444", lw=0.6)
    units = doc["calibration"]["input_units"]
    top.set_ylabel("before, mg")
    top.set_title("|a| − g per hold before correction ("
                  + ("offset removed, one common scale" if units == "raw" else "nominal scale")
                  + ") and after")
    after = [h["residual_mg"] for h in holds]
    noise = [h["noise_mg"] for h in holds]
    three = [3 * n for n in noise]
    bottom.vlines(idx, [-t for t in three], three, color="#cfe0f5", lw=width_pt, zorder=1)
    bottom.vlines(idx, [-n for n in noise], noise, color="#8fb5e3", lw=width_pt, zorder=1)
    colors = [REJECTED if h["rejected"] else ACCEPTED for h in holds]
    bottom.scatter(idx, after, color=colors, s=22, zorder=3)
    rms = doc["calibration"]["quality"].get("residual_rms_mg")
    if rms is not None:
        for s in (rms, -rms):
            bottom.axhline(s, color="#666", lw=0.6, ls="--", zorder=2)
        bottom.text(1.0, rms, f" rms {rms:.3f}", transform=bottom.get_yaxis_transform(),
                    fontsize=7, color="#444", va="bottom", ha="left")
    bottom.axhline(0, color="#444", lw=0.6)
    bottom.set_ylabel("after, mg")
    bottom.set_xlabel("hold")
    accepted = [a for a, h in zip(after, holds) if not h["rejected"]]
    if accepted:
        lim = max(max(abs(a) for a in accepted), 3 * max(noise)) * 1.3
        if any(h["rejected"] for h in holds):
            lim = max(lim, max(abs(a) for a in after) * 1.1)
        bottom.set_ylim(-lim, lim)
    bottom.set_xticks(idx if len(idx) <= 40 else idx[::max(1, len(idx) // 20)])
    handles = [plt.Rectangle((0, 0), 1, 1, color="#8fb5e3", label="±1 σ hold noise"),
               plt.Rectangle((0, 0), 1, 1, color="#cfe0f5", label="±3 σ"),
               plt.Line2D([], [], marker="o", ls="", color=ACCEPTED, label="accepted"),
               plt.Line2D([], [], marker="o", ls="", color=REJECTED, label="rejected")]
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=4,
               frameon=False, fontsize=8)
    return svg_of(fig, "residuals")


def figure_recording(rec, index):
    has_temp = "temp_c" in rec
    fig, axes = plt.subplots(2 if has_temp else 1, 1, figsize=(7.6, 3.6 if has_temp else 2.4),
                             sharex=True, squeeze=False)
    fig.subplots_adjust(left=0.1, right=0.97, top=0.88 if not has_temp else 0.92,
                        bottom=0.2 if not has_temp else 0.12, hspace=0.1)
    axes = [a[0] for a in axes]
    for ax in axes:
        for start, end in rec["holds"]:
            ax.axvspan(start, end, color="#cfe8d2", lw=0, zorder=0)
    axes[0].plot(rec["t_s"], rec["norm_error_mg"], color="#4a6f9c", lw=0.35)
    axes[0].set_ylabel("|a| − g, mg")
    # Moving samples reach hundreds of mg; the still holds, what matters, sit near zero.
    still = sorted(abs(v) for v in rec["norm_error_mg"])
    axes[0].set_ylim(-max(5.0, 4 * still[len(still) // 2]), max(5.0, 4 * still[len(still) // 2]))
    axes[0].set_title(f"recording {index}: corrected |a| − g over time (still holds shaded)")
    if has_temp:
        axes[1].plot(rec["t_s"], rec["temp_c"], color="#d84315", lw=0.8)
        axes[1].set_ylabel("temperature, °C")
    axes[-1].set_xlabel("time, s")
    return svg_of(fig, f"recording-{index}")


def figure_history(history):
    fig, ax = plt.subplots(figsize=(7.6, 2.6))
    fig.subplots_adjust(left=0.1, right=0.9, top=0.88, bottom=0.25)
    labels = [h.get("created_utc", h["source"]).replace("T", "\n").rstrip("Z") for h in history]
    labels.reverse()
    values = [h.get("predicted_rms_error_mg", float("nan")) for h in reversed(history)]
    x = list(range(len(history)))
    ax.plot(x, values, marker="o", color=ACCEPTED)
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("predicted error, mg")
    ax.set_title("stored calibrations, oldest to newest")
    temps = [h.get("temp_c") for h in reversed(history)]
    if any(t is not None for t in temps):
        ax2 = ax.twinx()
        ax2.plot(x, [t if t is not None else float("nan") for t in temps], marker="s",
                 color="#d84315", lw=0.8)
        ax2.set_ylabel("mean temperature, °C", color="#d84315")
        ax2.spines["right"].set_visible(True)
    return svg_of(fig, "history")


def figure_temperature_model(tm):
    """The offset's temperature model, when the calibration carries one: the zero-g offset
    b(T) = b + c (T - T0) per axis as the acceleration it causes (mg), with its 1 sigma band, and
    the predicted error at T below it; the temperatures the holds saw are shaded (outside them
    the terms are extrapolated)."""
    points = tm.get("curve") or []
    if not points:
        return ""
    has_predicted = any("predicted_rms_error_mg" in p for p in points)
    fig, axes = plt.subplots(2 if has_predicted else 1, 1, figsize=(7.6, 4.4 if has_predicted
                                                                    else 2.8), sharex=True,
                             squeeze=False)
    fig.subplots_adjust(left=0.1, right=0.97, top=0.93, bottom=0.12, hspace=0.12)
    ax = axes[0][0]
    t = [p["temp_c"] for p in points]
    seen = tm.get("seen_c")
    for a in (row[0] for row in axes):
        if isinstance(seen, list) and len(seen) == 2:
            a.axvspan(seen[0], seen[1], color="#eeeeee", lw=0, zorder=0)
        if tm.get("reference_c") is not None:
            a.axvline(tm["reference_c"], color="#888888", lw=0.7, ls=":")
    for axis, color in zip(range(3), ("#1f5fa8", "#2e7d32", "#d84315")):
        mid = [p["offset_mg"][axis] for p in points]
        band = [p.get("std_mg", [0, 0, 0])[axis] for p in points]
        ax.plot(t, mid, color=color, label="xyz"[axis])
        ax.fill_between(t, [m - b for m, b in zip(mid, band)], [m + b for m, b in zip(mid, band)],
                        color=color, alpha=0.2, lw=0)
    ax.set_ylabel("zero-g offset, mg")
    ax.legend(frameon=False, ncol=3, fontsize=8, loc="lower right", bbox_to_anchor=(1.0, 1.0),
              borderaxespad=0.2)
    if has_predicted:
        ax2 = axes[1][0]
        ax2.plot(t, [p.get("predicted_rms_error_mg", float("nan")) for p in points],
                 color=ACCEPTED)
        ax2.set_ylabel("predicted error, mg")
        ax2.set_ylim(bottom=0)
    axes[-1][0].set_xlabel("temperature, °C (shaded: seen by the holds; dotted: reference)")
    return svg_of(fig, "temperature-model")


def gyro_of(doc):
    gyro = doc.get("gyro") or doc.get("gyroscope")
    return gyro if isinstance(gyro, dict) else None


def figure_gyro_pairs(gyro):
    """Each turn between consecutive holds: the angle between the next hold's gravity direction
    and the previous one carried by the integrated rate, with the calibration and with the
    nominal correction (log scale: they differ by an order of magnitude); rejected turns red."""
    pairs = gyro.get("pairs") or []
    fig, ax = plt.subplots(figsize=(7.6, 2.8))
    fig.subplots_adjust(left=0.1, right=0.97, top=0.88, bottom=0.2)
    x = list(range(1, len(pairs) + 1))
    kept = [(i, p) for i, p in zip(x, pairs) if not p.get("rejected")]
    dropped = [(i, p) for i, p in zip(x, pairs) if p.get("rejected")]
    floor = 1e-3  # a residual of 0 still shows on the log axis
    ax.scatter([i for i, _ in kept], [max(p["uncalibrated_deg"], floor) for _, p in kept],
               s=14, color=BEFORE, label="nominal correction", zorder=2)
    ax.scatter([i for i, _ in kept], [max(p["residual_deg"], floor) for _, p in kept], s=18,
               color=ACCEPTED, label="calibrated", zorder=3)
    if dropped:
        ax.scatter([i for i, _ in dropped],
                   [max(p.get("residual_deg") or p.get("uncalibrated_deg") or floor, floor)
                    for _, p in dropped], s=26, marker="x", color=REJECTED, label="rejected",
                   zorder=3)
    q = gyro.get("quality", {})
    if q.get("residual_rms_deg") is not None:
        ax.axhline(max(q["residual_rms_deg"], floor), color=ACCEPTED, lw=0.8, ls="--")
    ax.set_yscale("log")
    ax.set_xlabel("turn (between hold n and n+1)")
    ax.set_ylabel("gravity direction error, °")
    ax.legend(frameon=False, fontsize=8, loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=3,
              borderaxespad=0.2)
    return svg_of(fig, "gyro-pairs")


CSS = """
:root { --ink:#1b1b1b; --muted:#666; --rule:#ddd; --bad:#c62828; --ok:#2e7d32; --warn:#b26a00; }
* { box-sizing: border-box; }
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       color: var(--ink); margin: 0 auto; padding: 16px; max-width: 1000px; }
h1 { font-size: 22px; margin: 0 0 4px; }
h2 { font-size: 17px; margin: 28px 0 6px; border-bottom: 2px solid var(--ink); padding-bottom: 2px; }
.sub { color: var(--muted); margin: 0 0 12px; }
.cards { display: grid; grid-template-columns: repeat(auto-fit, minmax(150px, 1fr)); gap: 8px; }
.card { border: 1px solid var(--rule); border-radius: 6px; padding: 8px 10px; }
.card .k { color: var(--muted); font-size: 12px; }
.card .v { font-size: 20px; font-weight: 600; font-variant-numeric: tabular-nums; }
.card .u { font-size: 12px; color: var(--muted); }
figure { margin: 8px 0; page-break-inside: avoid; break-inside: avoid; }
figure svg { width: 100%; height: auto; display: block; }
figcaption { color: var(--muted); font-size: 12.5px; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; font-size: 13px; width: 100%; }
th, td { padding: 3px 8px; border-bottom: 1px solid var(--rule); text-align: right; white-space: nowrap; }
th { background: #f4f4f4; }
td.l, th.l { text-align: left; }
td.reason { white-space: normal; text-align: left; color: var(--bad); min-width: 180px; }
tr.rejected td { color: var(--bad); }
.flag-out { color: var(--bad); font-weight: 600; }
.flag-prior { color: var(--warn); }
.flag-ok { color: var(--ok); }
.note { border-left: 3px solid var(--warn); padding: 4px 10px; background: #fff8e6; }
code { font-size: 12.5px; }
footer { color: var(--muted); font-size: 12px; margin-top: 24px; border-top: 1px solid var(--rule); padding-top: 6px; }
@media print {
  body { max-width: none; padding: 0; font-size: 11px; }
  h2 { page-break-after: avoid; break-after: avoid; }
  table { font-size: 10px; }
  section { page-break-inside: avoid; break-inside: avoid; }
  section.long { page-break-inside: auto; break-inside: auto; }
  @page { size: A4; margin: 14mm 12mm; }
}
"""


def card(key, value, unit="", test_id=None):
    attr = f' data-value="{esc(test_id)}"' if test_id else ""
    return (f'<div class="card"><div class="k">{esc(key)}</div>'
            f'<div class="v"{attr}>{esc(value)} <span class="u">{esc(unit)}</span></div></div>')


def section_summary(doc):
    cal = doc["calibration"]
    q = cal["quality"]
    holds = doc["holds"]
    rejected = sum(1 for h in holds if h["rejected"])
    out = ['<div class="cards">']
    reach = cal.get("reachable")
    if reach:
        out.append(card(f'predicted error within {reach["tilt_deg"]:.0f}° of rest',
                        fmt(reach.get("predicted_rms_error_mg")), "mg rms",
                        "reachable_predicted_mg"))
        if reach.get("predicted_bound_mg") is not None:
            # Over a small cap one unseen combination carries most of the error: one
            # calibration's error exceeds the RMS far more often than one time in ten, this
            # bound one time in ten.
            out.append(card(f'90 % bound within {reach["tilt_deg"]:.0f}° of rest',
                            fmt(reach.get("predicted_bound_mg")), "mg",
                            "reachable_bound_mg"))
    out.append(card("predicted error, all directions", fmt(q.get("predicted_rms_error_mg")),
                    "mg rms", "predicted_rms_error_mg"))
    out.append(card("residual |a| − g", fmt(q.get("residual_rms_mg")), "mg rms",
                    "residual_rms_mg"))
    out.append(card("worst accepted hold", fmt(q.get("residual_max_mg")), "mg",
                    "residual_max_mg"))
    out.append(card("distinct orientations", str(q["orientations"]),
                    f"{len(holds)} holds, {rejected} rejected"))
    nb = doc.get("next_best")
    if nb:
        out.append(card("after one more hold (next best"
                        + (", reachable)" if reach else ")"),
                        fmt(nb["predicted_rms_error_mg"]), "mg rms", "next_best_mg"))
    out.append("</div>")
    rows = [("model", cal["model"]), ("input units", cal["input_units"]),
            ("local gravity", f'{cal["gravity_mps2"]:.5f} m/s²'),
            ("solver", ("converged" if q["converged"] else "DID NOT CONVERGE")
             + f' in {q["iterations"]} iterations'
             + (f', condition number {q["condition_number"]:.3g}' if "condition_number" in q
                else ""))]
    sensor = cal["sensor"]
    s = sensor["kind"]
    if "bus" in sensor:
        s += f' on {sensor["bus"]}'
    if "address" in sensor:
        s += f' at 0x{sensor["address"]:02x}'
    if "range_g" in sensor:
        s += f', ±{sensor["range_g"]} g'
    if "source" in sensor:
        s += f', from {sensor["source"]}'
    rows.append(("sensor", s))
    m = cal["matrix"]
    rows.append(("correction", "a = M (p − b)"))
    out.append('<div class="scroll"><table class="meta">')
    for k, v in rows:
        out.append(f'<tr><th class="l">{esc(k)}</th><td class="l">{esc(v)}</td></tr>')
    out.append('<tr><th class="l">M (rows)</th><td class="l"><code>'
               + "<br>".join(esc("[" + ", ".join(f"{x:+.6g}" for x in r) + "]") for r in m)
               + "</code></td></tr>")
    out.append('<tr><th class="l">b</th><td class="l"><code>'
               + esc("[" + ", ".join(f"{x:.6g}" for x in cal["bias"]) + "]")
               + "</code></td></tr>")
    out.append("</table></div>")
    if cal["prior_dominated"]:
        out.append('<p class="note">Resting on the datasheet prior, not yet determined by the '
                   'data: <b>' + esc(" ".join(cal["prior_dominated"]))
                   + "</b>. Hold the sensor in the directions the error map shows bright.</p>")
    return "\n".join(out)


def section_orientations(doc, figs):
    nb = doc.get("next_best")
    caption = ("Each dot is one distinct orientation: the direction of the corrected reading "
               "(which way was up, sensor frame). Equal-area projection of each hemisphere; "
               "rings at 0°, 30° and 60° elevation; numbers are the holds of the table below.")
    text = ""
    if nb:
        text = (f'<p>Next best orientation: hold <b data-value="next_best_up">'
                f'{esc(direction(nb["up"]))}</b> up; the predicted error would go from '
                f'{fmt(nb["current_rms_error_mg"])} to <b>{fmt(nb["predicted_rms_error_mg"])}'
                f"</b> mg.</p>")
    return (f"<figure>{figs['orientations']}<figcaption>{caption}</figcaption></figure>"
            + text)


def section_error_map(doc, figs):
    em = doc.get("error_map")
    if not em:
        return ('<p class="note">No covariance stored: the error over directions is unbounded '
                "(the holds do not determine every parameter).</p>")
    caption = (f"Predicted RMS length of the error of the corrected acceleration when gravity "
               f"points along each direction, from the solver's covariance. Range "
               f'{fmt(em["min_mg"])} to {fmt(em["max_mg"])} mg (worst with '
               f'{esc(direction(em["max_up"]))} up); RMS over the sphere '
               f'<span data-value="error_map_rms_mg">{fmt(em["rms_mg"])}</span> mg. '
               f"Dots: holds; star: next best.")
    return f"<figure>{figs['error-map']}<figcaption>{caption}</figcaption></figure>"


def section_residuals(doc, figs):
    holds = doc["holds"]
    out = [f"<figure>{figs['residuals']}<figcaption>|a| − g of each hold's mean before and "
           "after correction; bands: that hold's own noise (standard deviation of the norm of "
           "its mean). Residuals far outside their band mean a model error (or a hold that moved),"
           " not noise.</figcaption></figure>"]
    has_temp = any("temp_c" in h for h in holds)
    out.append('<div class="scroll"><table id="holds"><tr><th>hold</th>'
               '<th class="l">up (sensor frame)</th><th>samples</th><th>segments</th>'
               + ("<th>temp °C</th>" if has_temp else "")
               + "<th>before mg</th><th>after mg</th><th>noise σ mg</th><th>after/σ</th>"
               '<th class="l">status</th></tr>')
    for h in holds:
        ratio = h["residual_mg"] / h["noise_mg"] if h["noise_mg"] > 0 else float("nan")
        status = ("rejected: " + h.get("reject_reason", "")) if h["rejected"] else "accepted"
        out.append(
            f'<tr class="{"rejected" if h["rejected"] else ""}" data-hold="{h["index"]}">'
            f'<td>{h["index"]}</td><td class="l">{esc(direction(h["up"]))}</td>'
            f'<td>{h["samples"]}</td><td>{h["segments"]}</td>'
            + (f'<td>{fmt(h.get("temp_c"), 1)}</td>' if has_temp else "")
            + f'<td>{fmt(h["before_mg"], 2, True)}</td>'
            f'<td class="residual">{fmt(h["residual_mg"], 3, True)}</td>'
            f'<td>{fmt(h["noise_mg"], 3)}</td><td>{fmt(ratio, 1, True)}</td>'
            f'<td class="{"reason" if h["rejected"] else "l"}">{esc(status)}</td></tr>')
    out.append("</table></div>")
    return "\n".join(out)


def section_parameters(doc):
    params = doc["parameters"]
    units = doc["calibration"]["input_units"]
    out = ['<div class="scroll"><table id="parameters"><tr><th class="l">parameter</th>'
           '<th class="l">meaning</th><th>value</th><th>std</th><th>in datasheet terms</th>'
           '<th>± std</th><th>datasheet</th><th class="l">status</th></tr>']
    outside = []
    for p in params:
        unit = p["shown_unit"]
        if "datasheet_limit" in p:
            limit = f'±{p["datasheet_limit"]:g} {unit}'
        else:
            limit = "– (raw units)" if unit == "mg" else "–"
        if p.get("outside"):
            status, cls = "OUTSIDE", "flag-out"
            outside.append(p["name"])
        elif p["prior_dominated"]:
            status, cls = "prior-dominated", "flag-prior"
        else:
            status, cls = "ok", "flag-ok"
        if p.get("outside") and p["prior_dominated"]:
            status += ", prior-dominated"
        std = f'{p["std"]:.3g}' if "std" in p else "–"
        digits = 3 if unit == "%" else 2
        out.append(
            f'<tr data-param="{esc(p["name"])}"><td class="l"><code>{esc(p["name"])}</code></td>'
            f'<td class="l">{esc(p["meaning"])}</td><td>{p["value"]:.7g}</td><td>{std}</td>'
            f'<td>{fmt(p.get("shown"), digits, True)} {esc(unit)}</td>'
            f'<td>{fmt(p.get("shown_std"), digits)}</td>'
            f'<td>{esc(limit)}</td><td class="l {cls}">{esc(status)}</td></tr>')
    out.append("</table></div>")
    note = ("Sensitivity and cross-axis terms in % of the nominal sensitivity, offsets in mg; "
            "datasheet: MPU6050 product specification (±3 % sensitivity, ±2 % cross-axis, "
            "±50/50/80 mg zero-g offset), the tolerances the solver's priors use.")
    if units == "raw":
        note += (" Raw units have no nominal: sensitivities are relative to their mean, so "
                 "only their spread is compared, and offsets have no known zero.")
    out.append(f"<p class=\"sub\">{esc(note)}</p>")
    if outside:
        out.append('<p class="note">Outside the datasheet range: <b>' + esc(" ".join(outside))
                   + "</b>. Real chips do exceed typical figures; a large excess can also mean a "
                   "bad hold or wrong units.</p>")
    return "\n".join(out)


def section_temperature(doc, figs):
    parts = []
    tm = doc.get("temperature_model") or doc.get("temperature")
    if isinstance(tm, dict):
        curve = tm.get("curve") or []
        if len(curve) >= 2:
            drift = tm.get("offset_drift_mg_per_c") or [float("nan")] * 3
            seen = tm.get("seen_c")
            at = {round(p["temp_c"]): p.get("predicted_rms_error_mg") for p in curve}
            cards = ['<div class="cards">',
                     card("offset drift x y z", " ".join(f"{d:+.3f}" for d in drift), "mg/°C",
                          "temperature_drift_mg_per_c"),
                     card("reference T0", fmt(tm.get("reference_c"), 1), "°C")]
            if isinstance(seen, list) and len(seen) == 2:
                cards.append(card("seen by the holds", f"{seen[0]:.1f} – {seen[1]:.1f}", "°C"))
                for t in (curve[0]["temp_c"], curve[-1]["temp_c"]):
                    cards.append(card(f"predicted error at {t:.0f} °C", fmt(at.get(round(t))),
                                      "mg"))
            cards.append("</div>")
            parts.extend(cards)
        fig = figs.get("temperature-model", "")
        if fig:
            parts.append(f"<figure>{fig}<figcaption>The zero-g offset b(T) as the acceleration it "
                         "causes, with its 1 σ band (from the stored covariance of b and its "
                         "drift), and the predicted error at each temperature; outside the "
                         "shaded temperatures the model is extrapolated.</figcaption></figure>")
        parts.append('<div class="scroll"><table><tr><th class="l">field</th>'
                     '<th class="l">value</th></tr>'
                     + "".join(f'<tr><td class="l">{esc(k)}</td><td class="l"><code>'
                               f"{esc(json.dumps(v))[:200]}</code></td></tr>"
                               for k, v in tm.items()
                               if k not in ("curve", "offset_drift_mg_per_c"))
                     + "</table></div>")
    return "\n".join(parts)


def section_gyro(doc, figs):
    """The gyroscope's calibration: its quality over the turns, the turns one by one (figure
    and table), and w = matrix (r - bias) with the standard deviations."""
    gyro = gyro_of(doc)
    if gyro is None:
        return ""
    q = gyro.get("quality", {})
    pairs = gyro.get("pairs") or []
    units = gyro.get("input_units", "?")
    parts = ['<div class="cards">',
             card("residual over the turns", fmt(q.get("residual_rms_deg")), "° rms",
                  "gyro_residual_rms_deg"),
             card("worst turn", fmt(q.get("residual_max_deg")), "°"),
             card("nominal correction", fmt(q.get("uncalibrated_rms_deg")), "° rms",
                  "gyro_uncalibrated_rms_deg"),
             card("turns used", f'{q.get("pairs", "–")} of {len(pairs)}', ""),
             card("zero-rate offset std", fmt(q.get("bias_std_dps"), 4), "°/s"),
             card("drift over the holds", fmt(q.get("bias_spread_dps"), 4), "°/s"),
             "</div>"]
    if "gyro-pairs" in figs:
        parts.append(f'<figure>{figs["gyro-pairs"]}<figcaption>Angle between each hold\'s gravity '
                     "direction and the previous hold\'s carried by the integrated rate: with "
                     "this calibration (blue; dashed: its RMS) and with the nominal correction "
                     "(grey).</figcaption></figure>")
    names = gyro.get("parameters", {}).get("names") or []
    std = dict(zip(names, gyro.get("parameters", {}).get("std") or []))
    prior = set(gyro.get("parameters", {}).get("prior_dominated") or [])
    matrix = gyro.get("matrix") or []
    rows = []
    for r, row in enumerate(matrix):
        cells = "".join(f"<td>{sig(v)} ± {sig(std.get(f'm{r}{c}'), 2)}"
                        f"{' (prior)' if f'm{r}{c}' in prior else ''}</td>"
                        for c, v in enumerate(row))
        bias = (gyro.get("bias") or [None] * 3)[r]
        rows.append(f'<tr><td class="l">row {r}</td>{cells}<td>{sig(bias, 8)} ± '
                    f"{sig(std.get(f'b{r}'), 2)}</td></tr>")
    parts.append(f'<p>w [rad/s] = matrix (r − bias), r in {esc(units)}, in the '
                 "accelerometer's calibrated frame.</p>")
    parts.append('<div class="scroll"><table id="gyro"><tr><th class="l"></th>'
                 "<th>matrix col 0</th><th>col 1</th><th>col 2</th>"
                 f"<th>bias ({esc(units)})</th></tr>{''.join(rows)}</table></div>")
    parts.append("<p>The turns, one by one (a rejected turn is not in the fit):</p>")
    turn_rows = "".join(
        f'<tr class="{"rejected" if p.get("rejected") else ""}" data-pair="{i}">'
        f'<td class="l">{i}</td><td>{p.get("from_hold")} → {p.get("to_hold")}</td>'
        f'<td>{fmt(p.get("rotation_deg"), 1)}</td><td>{fmt(p.get("uncalibrated_deg"))}</td>'
        f'<td class="pair-residual">{fmt(p.get("residual_deg"))}</td>'
        f'<td class="l">{esc(p.get("reject_reason", ""))}</td></tr>'
        for i, p in enumerate(pairs, start=1))
    parts.append('<div class="scroll"><table id="gyro-turns"><tr><th class="l">turn</th>'
                 "<th>holds</th><th>rotation °</th><th>nominal °</th><th>calibrated °</th>"
                 f'<th class="l">rejected because</th></tr>{turn_rows}</table></div>')
    return "\n".join(parts)


def section_history(doc, figs):
    history = doc["history"]
    out = [f"<figure>{figs['history']}<figcaption>Predicted error (and mean "
           "temperature of the holds) of each stored calibration.</figcaption></figure>"]
    out.append('<div class="scroll"><table id="history"><tr><th class="l">calibration</th>'
               '<th class="l">created (UTC)</th><th>predicted mg</th><th>residual mg</th>'
               "<th>orientations</th><th>temp °C</th></tr>")
    for h in history:
        out.append(f'<tr><td class="l">{esc(h["source"])}</td>'
                   f'<td class="l">{esc(h.get("created_utc", "–"))}</td>'
                   f'<td>{fmt(h.get("predicted_rms_error_mg"))}</td>'
                   f'<td>{fmt(h.get("residual_rms_mg"))}</td><td>{h["orientations"]}</td>'
                   f'<td>{fmt(h.get("temp_c"), 1)}</td></tr>')
    out.append("</table></div>")
    return "\n".join(out)


def figure_jobs(doc):
    """(name, function, argument) of every figure the document has data for."""
    jobs = [("orientations", figure_orientations, doc), ("residuals", figure_residuals, doc)]
    if doc.get("error_map"):
        jobs.append(("error-map", figure_error_map, doc))
    for i, rec in enumerate(doc.get("recordings", []), start=1):
        jobs.append((f"recording-{i}", lambda r, i=i: figure_recording(r, i), rec))
    tm = doc.get("temperature_model") or doc.get("temperature")
    if isinstance(tm, dict):
        jobs.append(("temperature-model", figure_temperature_model, tm))
    if doc.get("history"):
        jobs.append(("history", figure_history, doc["history"]))
    gyro = gyro_of(doc)
    if gyro is not None and gyro.get("pairs"):
        jobs.append(("gyro-pairs", figure_gyro_pairs, gyro))
    return jobs


def _draw(job_index):
    name, function, argument = _JOBS[job_index]
    return name, function(argument)


_JOBS = []


def render_figures(doc):
    """Every figure as SVG, drawn in parallel by forked workers (matplotlib's layout is the
    report's cost; the workers inherit the imported modules, so a fork costs little)."""
    global _JOBS
    _JOBS = figure_jobs(doc)
    workers = min(len(_JOBS), len(os.sched_getaffinity(0)))
    if workers <= 1:
        return dict(_draw(i) for i in range(len(_JOBS)))
    with multiprocessing.get_context("fork").Pool(workers) as pool:
        return dict(pool.map(_draw, range(len(_JOBS)), chunksize=1))


def render(doc):
    figs = render_figures(doc)
    cal = doc["calibration"]
    title = f'Accelerometer calibration — {cal["sensor"]["kind"]}'
    created = cal.get("created_utc", "time unknown")
    sections = [
        ("summary", "Summary", section_summary(doc)),
        ("orientations", "Orientations held", section_orientations(doc, figs)),
        ("error-map", "Predicted error over all directions", section_error_map(doc, figs)),
        ("residuals", "|a| − g per hold", section_residuals(doc, figs)),
        ("parameters", "Parameters", section_parameters(doc)),
    ]
    for i, rec in enumerate(doc.get("recordings", []), start=1):
        sections.append((f"recording-{i}", f"Recording {i}: {rec['source']}",
                         f"<figure>{figs[f'recording-{i}']}<figcaption>{rec['samples']} samples"
                         f"{', with temperature' if 'temp_c' in rec else ', no temperature column'}"
                         ".</figcaption></figure>"))
    temperature = section_temperature(doc, figs)
    if temperature:
        sections.append(("temperature", "Temperature", temperature))
    gyro = section_gyro(doc, figs)
    if gyro:
        sections.append(("gyro", "Gyroscope", gyro))
    if doc.get("history"):
        sections.append(("history", "Stored calibrations", section_history(doc, figs)))
    body = "\n".join(
        f'<section id="{sid}" class="{"long" if sid == "residuals" else ""}">'
        f"<h2>{esc(heading)}</h2>\n{content}</section>"
        for sid, heading, content in sections)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{esc(title)} ({esc(created)})</title>
<style>{CSS}</style></head>
<body>
<header><h1>{esc(title)}</h1>
<p class="sub">Calibration {esc(cal["source"])}, created {esc(created)}; model
{esc(cal["model"])}, {esc(cal["input_units"])} units. Errors are the RMS length of the error
vector of the corrected acceleration, in mg (1 mg = g/1000).</p></header>
{body}
<footer>accelcal report, format {esc(doc["format"])} {doc["version"]}; figures drawn with
matplotlib {esc(matplotlib.__version__)}.</footer>
</body></html>
"""


def main(argv):
    if len(argv) != 3:
        print("usage: render_report.py DOCUMENT.json OUTPUT.html", file=sys.stderr)
        return 2
    with open(argv[1], encoding="utf-8") as f:
        doc = json.load(f)
    if doc.get("format") != "accelcal-report" or doc.get("version") != 1:
        print(f"{argv[1]}: not an accelcal-report version 1 document", file=sys.stderr)
        return 2
    text = render(doc)
    with open(argv[2], "w", encoding="utf-8") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
