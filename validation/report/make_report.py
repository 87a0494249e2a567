#!/usr/bin/python3
"""HTML report of an `omnilivo suite` run: one self-contained file with the suite's tables and,
per run, plots drawn with matplotlib (Debian's python3-matplotlib; run with /usr/bin/python3):
top view of the aligned estimate against ground truth, position and rotation error over time,
estimated against true inverse exposure ratio per camera, adaptive sigma per camera, migrations
and visual points per frame, and NEES over time with its chi-square band when the run has one; for Monte Carlo suites
(results.json "nees_montecarlo") the ANEES over time across seeds with its chi-square band.

Usage: make_report.py DIR/results.json -o DIR/report.html

Inputs per run (written by `omnilivo simulate`, `omnilivo run` and the suite's evaluation):
  sequence_dir/groundtruth.tum, sequence_dir/exposure.csv,
  run_dir/trajectory_aligned.tum, run_dir/errors.csv, run_dir/frames.csv, run_dir/nees.csv.
A missing input leaves its plot out with a note; it never stops the report.
"""

import argparse
import base64
import csv
import html
import io
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_tum(path):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            v = [float(x) for x in line.split()]
            if len(v) == 8:
                rows.append(v)
    return rows


def read_csv(path):
    with open(path, newline="") as f:
        text = [line for line in f if line.strip()]
    if not text:
        return {}
    if text[0].startswith("#"):
        text[0] = text[0][1:]
    reader = csv.reader(text)
    header = [h.strip() for h in next(reader)]
    cols = {h: [] for h in header}
    for row in reader:
        for h, cell in zip(header, row):
            cols[h].append(cell.strip())
    return cols


def expand_packed(cols):
    """Per-camera cells packed as "a;b;c" (frames.csv *_per_cam) become columns name[0], ..."""
    out = dict(cols)
    for name, values in cols.items():
        if not any(";" in v for v in values):
            continue
        width = max(len(v.split(";")) for v in values)
        for i in range(width):
            out["%s[%d]" % (name, i)] = [
                (v.split(";")[i] if i < len(v.split(";")) else "") for v in values]
        del out[name]
    return out


def floats(values):
    out = []
    for v in values:
        try:
            out.append(float(v))
        except ValueError:
            out.append(math.nan)
    return out


def figure_html(fig, alt):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return '<img alt="%s" src="data:image/png;base64,%s">' % (html.escape(alt), data)


def note(text):
    return '<p class="note">%s</p>' % html.escape(text)


def frame_times(frames):
    if "t_ns" in frames:
        t = floats(frames["t_ns"])
        t0 = next((x for x in t if not math.isnan(x)), 0.0)
        return [(x - t0) * 1e-9 for x in t]
    return list(range(len(next(iter(frames.values()), []))))


def columns_like(frames, prefix):
    return [c for c in frames if c.startswith(prefix)]


def plot_top_view(seq_dir, run_dir):
    gt_path = os.path.join(seq_dir, "groundtruth.tum")
    est_path = os.path.join(run_dir, "trajectory_aligned.tum")
    if not (os.path.exists(gt_path) and os.path.exists(est_path)):
        return note("top view: groundtruth.tum or trajectory_aligned.tum missing")
    gt, est = read_tum(gt_path), read_tum(est_path)
    fig, ax = plt.subplots(figsize=(5, 4.5))
    ax.plot([r[1] for r in gt], [r[2] for r in gt], "k-", lw=1.2, label="ground truth")
    ax.plot([r[1] for r in est], [r[2] for r in est], "r-", lw=1.0, label="estimate (SE3-aligned)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)
    ax.set_title("top view")
    return figure_html(fig, "top view")


def plot_errors(run_dir):
    path = os.path.join(run_dir, "errors.csv")
    if not os.path.exists(path):
        return note("errors: errors.csv missing (the run was not evaluated)")
    e = read_csv(path)
    t = floats(e.get("t_s", []))
    if not t:
        return note("errors: no matched poses")
    t = [x - t[0] for x in t]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
    a1.plot(t, [x * 100 for x in floats(e["translation_m"])], "b-", lw=1)
    a1.set_ylabel("position error [cm]")
    a2.plot(t, floats(e["rotation_deg"]), "m-", lw=1)
    a2.set_ylabel("rotation error [deg]")
    a2.set_xlabel("t [s]")
    a1.set_title("absolute error after SE3 alignment")
    return figure_html(fig, "errors over time")


def true_exposure_ratios(seq_dir):
    """{camera: (t, t_0 / t_c)} from exposure.csv; camera 0 fixes the gauge."""
    path = os.path.join(seq_dir, "exposure.csv")
    if not os.path.exists(path):
        return None
    e = read_csv(path)
    cam_col = next((c for c in ("camera", "camera_index", "cam") if c in e), None)
    exp_col = next((c for c in e if c.startswith("exposure")), None)
    t_col = next((c for c in ("t_s", "t", "time_s", "t_ns") if c in e), None)
    if cam_col is None or exp_col is None or t_col is None:
        return None
    scale = 1e-9 if t_col == "t_ns" else 1.0
    per_cam = {}
    for t, cam, x in zip(floats(e[t_col]), e[cam_col], floats(e[exp_col])):
        per_cam.setdefault(cam, []).append((t * scale, x))
    cams = list(per_cam)
    if not cams:
        return None
    ref = dict(per_cam[cams[0]])
    out = {}
    for cam in cams:
        pts = [(t, ref[t] / x) for t, x in per_cam[cam] if t in ref and x > 0]
        if pts:
            t0 = pts[0][0]
            out[cam] = ([p[0] - t0 for p in pts], [p[1] for p in pts])
    return out


def plot_tau(seq_dir, frames):
    taus = columns_like(frames, "tau_per_cam[")
    if not taus:
        return note("inverse exposure: not in frames.csv (vision off)")
    t = frame_times(frames)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    ref = floats(frames[taus[0]])
    for c in taus:
        v = floats(frames[c])
        ratio = [a / b if b and not math.isnan(b) else math.nan for a, b in zip(v, ref)]
        line, = ax.plot(t, ratio, lw=1.2, label="estimated, camera %s" % c[len("tau_per_cam"):])
        # The estimator's 1-sigma band of the ratio (std of log(tau_c / tau_0)), where known.
        std_col = "tau_ratio_log_std_per_cam" + c[len("tau_per_cam"):]
        if std_col in frames and c != taus[0]:
            s = floats(frames[std_col])
            lo = [r * math.exp(-d) if not math.isnan(d) else math.nan for r, d in zip(ratio, s)]
            hi = [r * math.exp(d) if not math.isnan(d) else math.nan for r, d in zip(ratio, s)]
            ax.fill_between(t, lo, hi, color=line.get_color(), alpha=0.15, lw=0)
    truth = true_exposure_ratios(seq_dir)
    if truth:
        for cam, (tt, r) in truth.items():
            ax.plot(tt, r, "--", lw=0.8, label="true t_0 / t_c, %s" % cam)
    # The y range of the lines, not of the bands (std 0.7 before a camera is tied to camera 0).
    ys = [y for ln in ax.get_lines() for y in ln.get_ydata() if not math.isnan(y)]
    if ys:
        pad = 0.1 * (max(ys) - min(ys)) + 0.02
        ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tau_c / tau_0")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("inverse exposure per camera, relative to camera 0")
    return figure_html(fig, "inverse exposure")


def plot_columns(frames, prefixes, title, ylabel, missing):
    cols = [c for p in prefixes for c in columns_like(frames, p)]
    if not cols:
        return note(missing)
    t = frame_times(frames)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for c in cols:
        ax.plot(t, floats(frames[c]), lw=1.0, label=c)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(title)
    return figure_html(fig, title)


MEMORY_COLUMNS = ["rss_mb", "visual_map_mb", "voxel_map_mb", "colored_map_mb", "map_cloud_mb"]


def plot_memory(frames):
    """The resident set and the structures' sizes over time (frames.csv's memory columns)."""
    cols = [c for c in MEMORY_COLUMNS if c in frames]
    if not cols:
        return note("memory: not in frames.csv (older run)")
    t = frame_times(frames)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for c in cols:
        ax.plot(t, floats(frames[c]), lw=1.0, label=c)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("MB")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("memory over time")
    return figure_html(fig, "memory over time")


def minute_table(frames):
    """Per minute: mean frame and vision time of the frames with a pose, RSS at its end."""
    if "total_ms" not in frames or "outcome" not in frames:
        return ""
    t = frame_times(frames)
    total, vision = floats(frames["total_ms"]), floats(frames.get("vision_ms", []))
    rss = floats(frames.get("rss_mb", []))
    rows = {}
    for i, outcome in enumerate(frames["outcome"]):
        m = int(t[i] // 60) if not math.isnan(t[i]) else -1
        r = rows.setdefault(m, {"n": 0, "total": 0.0, "vision": 0.0, "rss": math.nan})
        if i < len(rss):
            r["rss"] = rss[i]
        if outcome not in ("updated", "vision_only", "map_initialized"):
            continue
        r["n"] += 1
        r["total"] += total[i]
        r["vision"] += vision[i] if i < len(vision) and not math.isnan(vision[i]) else 0.0
    if len(rows) < 2:
        return ""
    lines = ["<table><tr><th>minute</th><th>frames</th><th>frame ms</th><th>vision ms</th>"
             "<th>RSS MB (end)</th></tr>"]
    for m in sorted(k for k in rows if k >= 0):
        r = rows[m]
        n = max(r["n"], 1)
        lines.append("<tr><td>%d</td><td>%d</td><td>%.2f</td><td>%.2f</td><td>%.1f</td></tr>" % (
            m, r["n"], r["total"] / n, r["vision"] / n, r["rss"]))
    lines.append("</table>")
    return "\n".join(lines)


def chi2_band(dof, runs, p=0.95):
    """Two-sided band of the average NEES of `runs` runs with `dof` each (Wilson-Hilferty)."""
    k = dof * runs
    z = 1.959963984540054 if p == 0.95 else 2.5758293035489
    lo = k * (1 - 2 / (9 * k) - z * math.sqrt(2 / (9 * k))) ** 3
    hi = k * (1 - 2 / (9 * k) + z * math.sqrt(2 / (9 * k))) ** 3
    return lo / runs, hi / runs


def plot_nees(run_dir):
    path = os.path.join(run_dir, "nees.csv")
    if not os.path.exists(path):
        return ""
    n = read_csv(path)
    t = floats(n.get("t_s", []))
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for c in n:
        if c.startswith("nees"):
            ax.plot(t, floats(n[c]), lw=1.0, label=c)
    lo, hi = chi2_band(3, 1)
    ax.axhspan(lo, hi, color="g", alpha=0.15, label="95%% chi-square band (3 dof)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("NEES")
    ax.legend(fontsize=7)
    ax.set_title("NEES over time")
    return figure_html(fig, "NEES")


def plot_montecarlo(entry):
    """ANEES per time step over the seeds' runs (position, orientation) with the 95% band of
    chi2(3N)/N, from one results.json "nees_montecarlo" entry."""
    title = "%s / %s: ANEES over %d runs" % (entry.get("scenario", "?"), entry.get("variant", "?"),
                                            entry.get("runs", 0))
    if not entry.get("runs"):
        return note(title + ": no run with NEES")
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for ax, key in zip(axes, ("position", "orientation")):
        q = entry.get(key, {})
        t = q.get("t_s", [])
        a = [math.nan if v is None else v for v in q.get("anees", [])]
        if t:
            t0 = t[0]
            ax.plot([x - t0 for x in t], a, "b-", lw=1.0, label="ANEES %s" % key)
        band = q.get("band", [None, None])
        if band[0] is not None and band[1] is not None:
            ax.axhspan(band[0], band[1], color="g", alpha=0.2,
                       label="%.0f%% band [%.2f, %.2f]" % (100 * entry.get("confidence", 0.95),
                                                           band[0], band[1]))
        ax.axhline(q.get("dof", 3), color="g", lw=0.8, ls="--")
        finite = [v for v in a if not math.isnan(v) and v > 0]
        if finite and max(finite) > 30 * q.get("dof", 3):
            ax.set_yscale("log")
        mean = q.get("mean")
        ax.set_ylabel("ANEES %s" % key)
        ax.set_title("%s: mean %s, %.0f%% of %d steps in band" % (
            key, "%.2f" % mean if mean is not None else "–",
            100 * q.get("fraction_in_band", 0.0), q.get("steps", 0)), fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1].set_xlabel("t [s] (from the first step)")
    fig.suptitle(title, fontsize=10)
    return figure_html(fig, title)


def markdown_tables_to_html(md):
    """The suite's results.md (headings, tables, lists, paragraphs) as HTML."""
    out, table = [], []

    def flush():
        if not table:
            return
        out.append("<table>")
        for i, row in enumerate(table):
            if i == 1 and set(row.replace("|", "").strip()) <= set(":- "):
                continue
            cells = [c.strip() for c in row.strip().strip("|").split("|")]
            tag = "th" if i == 0 else "td"
            tds = []
            for c in cells:
                text = html.escape(c)
                if text.startswith("**") and text.endswith("**"):
                    text = "<b>%s</b>" % text[2:-2]
                tds.append("<%s>%s</%s>" % (tag, text, tag))
            out.append("<tr>%s</tr>" % "".join(tds))
        out.append("</table>")
        table.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush()
        if line.startswith("## "):
            out.append("<h2>%s</h2>" % html.escape(line[3:]))
        elif line.startswith("### "):
            out.append("<h3>%s</h3>" % html.escape(line[4:]))
        elif line.startswith("# "):
            out.append("<h1>%s</h1>" % html.escape(line[2:]).replace("`", ""))
        elif line.startswith("- "):
            out.append("<p class='fail'>%s</p>" % html.escape(line[2:]))
        elif line.strip():
            out.append("<p>%s</p>" % re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", html.escape(line)))
    flush()
    return "\n".join(out)


STYLE = """
body { font-family: sans-serif; margin: 2em; color: #222; max-width: 1300px; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em 0; }
th, td { border: 1px solid #bbb; padding: 3px 9px; text-align: right; }
th:first-child, td:first-child { text-align: left; }
th { background: #eee; }
.run { border-top: 2px solid #888; margin-top: 2em; padding-top: 0.5em; }
.plots img { margin: 4px; border: 1px solid #ddd; vertical-align: top; }
.note { color: #777; font-style: italic; display: inline-block; margin: 1em; }
.fail { color: #b00; }
.ok { color: #070; }
"""


def run_section(run):
    status = "ok" if run.get("passed") else "fail"
    ate = run.get("ate_rmse_m")
    head = "%s &nbsp; <span class='%s'>%s</span>" % (
        html.escape(run["label"]), status, html.escape(run.get("verdict", "")))
    facts = "ATE RMSE %s m, %s frames (%s failed), %s ms/frame mean, %s MB peak" % (
        "%.4f" % ate if ate is not None else "–", run.get("frames"), run.get("failed_frames"),
        "%.2f" % run["frame_ms_mean"] if run.get("frame_ms_mean") is not None else "–",
        "%.0f" % run["peak_rss_mb"] if run.get("peak_rss_mb") is not None else "–")
    if run.get("rtf_run") is not None:
        facts += ", RTF run %.2f" % run["rtf_run"]
        if run.get("rtf_chain") is not None:
            facts += " (chain %.2f)" % run["rtf_chain"]
    if run.get("nees_position_mean") is not None:
        facts += ", mean NEES position %.2f, orientation %s" % (
            run["nees_position_mean"], "%.2f" % run["nees_orientation_mean"]
            if run.get("nees_orientation_mean") is not None else "–")
    seq_dir, run_dir = run["sequence_dir"], run["run_dir"]
    frames_path = os.path.join(run_dir, "frames.csv")
    frames = expand_packed(read_csv(frames_path)) if os.path.exists(frames_path) else {}
    plots = [plot_top_view(seq_dir, run_dir), plot_errors(run_dir)]
    if frames:
        plots.append(plot_tau(seq_dir, frames))
        plots.append(plot_columns(frames, ["sigma_per_cam"], "adaptive photometric sigma per camera",
                                  "sigma", "adaptive sigma: not in frames.csv (vision off)"))
        plots.append(plot_columns(frames, ["vis_migrations", "vis_cross_view", "vis_points_per_cam"],
                                  "migrations and visual points per frame", "count",
                                  "visual points: not in frames.csv (vision off)"))
        plots.append(plot_memory(frames))
        plots.append(minute_table(frames))
    else:
        plots.append(note("frames.csv missing"))
    plots.append(plot_nees(run_dir))
    return "<div class='run'><h3>%s</h3><p>%s</p><div class='plots'>%s</div></div>" % (
        head, html.escape(facts), "\n".join(p for p in plots if p))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="results.json of `omnilivo suite`")
    parser.add_argument("-o", "--output", required=True, help="report.html to write")
    args = parser.parse_args()
    with open(args.results) as f:
        results = json.load(f)
    md_path = os.path.join(os.path.dirname(args.results), "results.md")
    tables = ""
    if os.path.exists(md_path):
        with open(md_path) as f:
            tables = markdown_tables_to_html(f.read())
    montecarlo = results.get("nees_montecarlo") or []
    if montecarlo:
        plots = []
        for entry in montecarlo:
            try:
                plots.append(plot_montecarlo(entry))
            except Exception as e:  # noqa: BLE001 - a broken entry must not lose the report
                plots.append(note("could not draw the ANEES: %s" % e))
        tables += "<h2>Monte Carlo NEES</h2><div class='plots'>%s</div>" % "\n".join(plots)
    sections = []
    for run in results.get("runs", []):
        try:
            sections.append(run_section(run))
        except Exception as e:  # one broken run must not lose the report of the others
            sections.append("<div class='run'><h3>%s</h3>%s</div>" % (
                html.escape(run.get("label", "?")), note("could not draw: %s" % e)))
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>Omni-LIVO suite %s</title>"
            "<style>%s</style></head><body>%s<h2>Runs</h2>%s</body></html>") % (
                html.escape(results.get("suite", "")), STYLE, tables, "\n".join(sections))
    tmp = args.output + ".tmp"
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, args.output)
    print("report: %s (%d runs)" % (args.output, len(sections)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
