#!/usr/bin/python3
"""Plots of a run folder's analysis tables (written by `mpcde-log analyze`):

    plot_run.py DIR            DIR/top_view.png and DIR/distance_yaw.png
    plot_run.py DIR --video    DIR/run.mp4, the animated top view (needs ffmpeg)
"""

import argparse
import json
import math
import os
import shutil
import subprocess

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import collections, lines, patches  # noqa: E402

from mpcde_csv import InputError, ToolError, number, read_table, run_main  # noqa: E402

VIDEO_FPS = 10  # frames per simulated second: one per paths.csv sample
VIDEO_DPI = 100
MODE_COLOURS = {"tracking": "#9e9e9e", "exploring": "#4c72b0", "observing": "#dd8452"}
SHADE_ALPHA = 0.22  # the observed area, lightly
# What the plots read of analysis.json.
FACTS = ("scenario", "seed", "success", "sim_time_s", "bounds", "drone_radius_m", "collision_distance_m",
         "swarm_clearance_m", "camera", "observed_grid", "drones")


def xy_pairs(text):
    """Polygon vertices "x y x y ..." as an (n, 2) array."""
    values = [float(v) for v in text.split()]
    if len(values) % 2:
        raise ValueError(text)
    return np.array(values).reshape(-1, 2)


class Run:
    """The tables of one analysed run, split per drone."""

    def __init__(self, folder):
        self.folder = folder
        facts_path = os.path.join(folder, "analysis.json")
        try:
            with open(facts_path) as f:
                self.facts = json.load(f)
        except OSError as e:
            raise InputError(f"{facts_path}: cannot open ({e.strerror}): run mpcde-log analyze first") from None
        except json.JSONDecodeError as e:
            raise InputError(f"{facts_path}:{e.lineno}: not valid JSON ({e.msg})") from None
        missing = [k for k in FACTS if k not in self.facts]
        if missing:
            raise InputError(f"{facts_path}: no {', '.join(missing)}: rerun mpcde-log analyze")
        table = lambda name, columns: read_table(os.path.join(folder, name), columns)  # noqa: E731
        self.ids = [d["id"] for d in self.facts["drones"]]
        self.colour = {i: plt.get_cmap("tab10")(k % 10) for k, i in enumerate(self.ids)}
        self.paths = self._per_drone(table("paths.csv", {"t_s": float, "id": int, "x_m": float, "y_m": float,
                                                         "yaw_rad": float}))
        self.nearest = self._per_drone(table("nearest.csv", {"t_s": float, "id": int, "distance_m": float}))
        self.modes = self._per_drone(table("yaw_modes.csv", {"t_s": float, "id": int, "mode_name": str}))
        self.observed = table("observed.csv", {"id": int, "x_m": float, "y_m": float, "t_s": float})
        self.obstacles = table("obstacles.csv", {"shape": str, "center_x_m": float, "center_y_m": float,
                                                 "radius_m": float, "vertices_xy_m": xy_pairs})
        self.collisions = table("collisions.csv", {"t_s": float, "kind": str, "ids": str, "x_m": number,
                                                   "y_m": number})
        b = self.facts["bounds"]
        self.x_range = (b["min"][0], b["max"][0])
        self.y_range = (b["min"][1], b["max"][1])

    def _per_drone(self, table):
        ids = np.array(table["id"], dtype=int)
        return {i: {c: np.array(v)[ids == i] for c, v in table.items() if c != "id"} for i in self.ids}

    def figure(self, width_in, legend_in=0.0):
        """A figure and axes for a top view, sized to the bounds, LEGEND_IN wider for a legend."""
        aspect = (self.y_range[1] - self.y_range[0]) / (self.x_range[1] - self.x_range[0])
        fig, ax = plt.subplots(figsize=(width_in + legend_in, width_in * min(max(aspect, 0.3), 3)))
        ax.set_aspect("equal")
        ax.set_xlim(self.x_range[0] - 0.5, self.x_range[1] + 0.5)
        ax.set_ylim(self.y_range[0] - 0.5, self.y_range[1] + 0.5)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.add_patch(patches.Rectangle((self.x_range[0], self.y_range[0]), self.x_range[1] - self.x_range[0],
                                       self.y_range[1] - self.y_range[0], fill=False, edgecolor="black", lw=1.2))
        ax.add_collection(self._obstacle_patches())
        for d in self.facts["drones"]:
            c = self.colour[d["id"]]
            ax.plot(*d["start"][:2], "o", color=c, ms=7, mec="black", mew=0.6, zorder=4)
            ax.plot(*d["goal"][:2], "*", color=c, ms=12, mec="black", mew=0.6, zorder=4)
        return fig, ax

    def _obstacle_patches(self):
        shapes = []
        for shape, cx, cy, r, vertices in zip(*(self.obstacles[c] for c in (
                "shape", "center_x_m", "center_y_m", "radius_m", "vertices_xy_m"))):
            if shape == "cylinder":
                shapes.append(patches.Circle((cx, cy), r))
            else:
                shapes.append(patches.Polygon(vertices, closed=True))
        return collections.PatchCollection(shapes, facecolor="#6b4f2a", edgecolor="#3b2a14", lw=0.5, zorder=3)

    def observed_layer(self):
        """Per floor cell: the colour of the drone that saw it first, and when (inf: never)."""
        grid = self.facts["observed_grid"]
        cell, nx, ny = grid["cell_m"], grid["nx"], grid["ny"]
        first = np.full((ny, nx), np.inf)
        rgb = np.ones((ny, nx, 3))
        o = self.observed
        ix = np.floor((np.array(o["x_m"]) - self.x_range[0]) / cell).astype(int).clip(0, nx - 1)
        iy = np.floor((np.array(o["y_m"]) - self.y_range[0]) / cell).astype(int).clip(0, ny - 1)
        t = np.array(o["t_s"])
        # Latest first, so that the earliest sighting of a cell is written last and kept.
        for k in np.argsort(-t, kind="stable"):
            if o["id"][k] in self.colour:
                first[iy[k], ix[k]] = t[k]
                rgb[iy[k], ix[k]] = self.colour[o["id"][k]][:3]
        extent = (self.x_range[0], self.x_range[0] + nx * cell, self.y_range[0], self.y_range[0] + ny * cell)
        return rgb, first, extent

    def damage_note(self):
        """A line for titles when the log was damaged (the full report is in analysis.json)."""
        if not self.facts.get("log_damage"):
            return ""
        ends = [p["t_s"][-1] for p in self.paths.values() if len(p["t_s"])]
        return f"\nlog damaged: tables end at t = {max(ends, default=0):.1f} s (see analysis.json)"


def top_view(run):
    fig, ax = run.figure(8.5, legend_in=2.5)
    rgb, first, extent = run.observed_layer()
    rgba = np.dstack([rgb, np.where(np.isfinite(first), SHADE_ALPHA, 0.0)])
    ax.imshow(rgba, extent=extent, origin="lower", interpolation="nearest", zorder=1)
    for i in run.ids:
        p = run.paths[i]
        c = run.colour[i]
        ax.plot(p["x_m"], p["y_m"], color=c, lw=1.6, zorder=4, label=f"drone {i}")
        # Camera heading every simulated second: the first sample at or after each whole second.
        if len(p["t_s"]):
            marks = np.unique(np.searchsorted(p["t_s"], np.arange(0, p["t_s"][-1] + 1e-9, 1.0) - 1e-6))
            marks = marks[marks < len(p["t_s"])]
            ax.quiver(p["x_m"][marks], p["y_m"][marks], np.cos(p["yaw_rad"][marks]), np.sin(p["yaw_rad"][marks]),
                      color=c, angles="xy", scale_units="xy", scale=1.0, width=0.0025, headwidth=4,
                      headlength=4, headaxislength=3.5, zorder=5)
    col = run.collisions
    if col["t_s"]:
        ax.scatter(col["x_m"], col["y_m"], marker="X", s=160, c="red", edgecolors="black", zorder=6,
                   label="collision")
        for x, y, kind, ids, t in zip(col["x_m"], col["y_m"], col["kind"], col["ids"], col["t_s"]):
            if np.isfinite(x):
                ax.annotate(f"{kind} {ids} @ {t:.1f} s", (x, y), xytext=(6, 6), textcoords="offset points",
                            color="red", fontsize=8, zorder=6)
    f = run.facts
    ax.set_title(f"{f['scenario']} (seed {f['seed']}): {'success' if f['success'] else 'failure'}, "
                 f"{len(col['t_s'])} collision(s), {f['sim_time_s']:.1f} s{run.damage_note()}", fontsize=10)
    grey = "#777777"
    ax.legend(handles=ax.get_legend_handles_labels()[0] + [
        lines.Line2D([], [], marker="o", ls="", color=grey, mec="black", label="start"),
        lines.Line2D([], [], marker="*", ls="", ms=10, color=grey, mec="black", label="goal"),
        lines.Line2D([], [], marker=r"$\rightarrow$", ls="", ms=10, color=grey, label="camera heading, 1 s"),
        patches.Patch(color=grey, alpha=SHADE_ALPHA, label="observed (first viewer's colour)")],
        loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8, framealpha=0.85)
    return save(fig, os.path.join(run.folder, "top_view.png"))


def distance_yaw(run):
    """Like the paper's Fig. 12: the yaw of every drone (and its planner's mode, when logged)
    above each drone's distance to its nearest neighbour."""
    has_modes = any(len(run.modes[i]["t_s"]) for i in run.ids)
    ratios = [3, 1.2, 3] if has_modes else [3, 3]
    fig, axes = plt.subplots(len(ratios), 1, sharex=True, figsize=(10, 7.5),
                             gridspec_kw={"height_ratios": ratios})
    yaw_ax, dist_ax = axes[0], axes[-1]
    for i in run.ids:
        p = run.paths[i]
        yaw = p["yaw_rad"].astype(float)
        t = p["t_s"].astype(float)
        # No line across the jump from +pi to -pi.
        wraps = np.where(np.abs(np.diff(yaw)) > math.pi)[0] + 1
        yaw_ax.plot(np.insert(t, wraps, np.nan), np.insert(yaw, wraps, np.nan), color=run.colour[i], lw=1.2,
                    label=f"drone {i}")
        n = run.nearest[i]
        dist_ax.plot(n["t_s"], n["distance_m"], color=run.colour[i], lw=1.2)
    yaw_ax.set_ylabel("yaw [rad]")
    yaw_ax.set_ylim(-math.pi - 0.2, math.pi + 0.2)
    yaw_ax.set_yticks([-math.pi, -math.pi / 2, 0, math.pi / 2, math.pi], ["-π", "-π/2", "0", "π/2", "π"])
    yaw_ax.legend(loc="lower left", bbox_to_anchor=(0, 1), fontsize=8, ncol=min(len(run.ids), 8), frameon=False)
    if has_modes:
        mode_strip(run, axes[1])
    f = run.facts
    dist_ax.axhline(f["collision_distance_m"], color="red", ls="--", lw=1,
                    label=f"collision: 2 x radius = {f['collision_distance_m']:.2f} m")
    dist_ax.axhline(f["swarm_clearance_m"], color="darkorange", ls=":", lw=1.5,
                    label=f"C_s = {f['swarm_clearance_m']:.2f} m")
    top = max([np.max(run.nearest[i]["distance_m"]) for i in run.ids if len(run.nearest[i]["t_s"])] + [1.0])
    dist_ax.set_ylim(0, min(top * 1.05, 8.0))
    dist_ax.set_ylabel("distance to nearest drone [m]")
    dist_ax.set_xlabel("t [s]")
    dist_ax.legend(loc="upper right", fontsize=7)
    for t in run.collisions["t_s"]:
        for ax in axes:
            ax.axvline(t, color="red", lw=1, alpha=0.7)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"{f['scenario']} (seed {f['seed']}): yaw and distance to the nearest drone{run.damage_note()}",
                 fontsize=10)
    return save(fig, os.path.join(run.folder, "distance_yaw.png"))


def mode_strip(run, ax):
    """The yaw planner's mode, one row per drone: each plan holds until the next."""
    for row, i in enumerate(run.ids):
        m = run.modes[i]
        t = m["t_s"]
        for k in range(len(t)):
            end = t[k + 1] if k + 1 < len(t) else t[k] + 0.1
            ax.broken_barh([(t[k], end - t[k])], (row - 0.4, 0.8), color=MODE_COLOURS.get(m["mode_name"][k], "black"))
    ax.set_yticks(range(len(run.ids)), [str(i) for i in run.ids], fontsize=7)
    ax.set_ylabel("mode")
    ax.legend(handles=[patches.Patch(color=c, label=n) for n, c in MODE_COLOURS.items()], loc="lower right",
              bbox_to_anchor=(1, 1), fontsize=7, ncol=3, frameon=False)


def video(run):
    """The top view at VIDEO_FPS frames per simulated second, piped to ffmpeg: the static scene
    is drawn once and each frame redraws only what moves."""
    ffmpeg = shutil.which("ffmpeg")
    if not ffmpeg:
        raise ToolError("ffmpeg not found on PATH: install it (apt-get install ffmpeg; "
                         "tools/install_deps.sh does) to render videos")
    times = np.unique(np.concatenate([run.paths[i]["t_s"] for i in run.ids]))
    if not len(times):
        raise InputError(f"{os.path.join(run.folder, 'paths.csv')}: no samples to animate")
    fig, ax = run.figure(8)
    # H.264 in yuv420p needs even pixel sizes.
    fig.set_size_inches(*(2 * round(v * VIDEO_DPI / 2) / VIDEO_DPI for v in fig.get_size_inches()))
    fig.set_dpi(VIDEO_DPI)
    ax.set_title(f"{run.facts['scenario']} (seed {run.facts['seed']}): camera fields of view", fontsize=10)
    fig.tight_layout()
    rgb, first, extent = run.observed_layer()
    rgba = np.dstack([rgb * 255, np.zeros(first.shape)]).astype(np.uint8)
    shade = ax.imshow(rgba, extent=extent, origin="lower", interpolation="nearest", zorder=1, animated=True)
    cam = run.facts["camera"]
    half_fov = math.degrees(cam["hfov_rad"]) / 2
    radius = max(run.facts["drone_radius_m"], 0.12)  # never smaller than a few pixels
    moving = {}
    for i in run.ids:
        c = run.colour[i]
        line, = ax.plot([], [], color=c, lw=1.4, animated=True)
        wedge = ax.add_patch(patches.Wedge((0, 0), cam["max_range_m"], 0, 0, facecolor=(*c[:3], 0.12),
                                           edgecolor=(*c[:3], 0.7), lw=0.8, animated=True))
        body = ax.add_patch(patches.Circle((0, 0), radius, facecolor=c, edgecolor="black", lw=0.8, animated=True))
        moving[i] = (line, wedge, body)
    col = run.collisions
    col_xy = np.column_stack([col["x_m"], col["y_m"]]) if col["t_s"] else np.zeros((0, 2))
    col_t = np.array(col["t_s"])
    hits = ax.scatter([], [], marker="X", s=160, c="red", edgecolors="black", animated=True)
    clock = ax.text(0.0, 1.01, "", transform=ax.transAxes, va="bottom", fontsize=10, family="monospace",
                    animated=True)
    ax.legend(handles=[lines.Line2D([], [], color=run.colour[i], marker="o", label=f"drone {i}") for i in run.ids],
              loc="upper right", fontsize=8, framealpha=0.85)
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    width, height = fig.canvas.get_width_height()
    out = os.path.join(run.folder, "run.mp4")
    encoder = subprocess.Popen(
        [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{width}x{height}",
         "-r", str(VIDEO_FPS), "-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p", out],
        stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        for t in times:
            fig.canvas.restore_region(background)
            rgba[..., 3] = np.where(first <= t, round(255 * SHADE_ALPHA), 0)
            shade.set_data(rgba)
            ax.draw_artist(shade)
            for i in run.ids:
                p = run.paths[i]
                k = np.searchsorted(p["t_s"], t, side="right")
                if k == 0:
                    continue
                line, wedge, body = moving[i]
                x, y, yaw = p["x_m"][k - 1], p["y_m"][k - 1], math.degrees(p["yaw_rad"][k - 1])
                line.set_data(p["x_m"][:k], p["y_m"][:k])
                wedge.set(center=(x, y), theta1=yaw - half_fov, theta2=yaw + half_fov)
                body.set_center((x, y))
                for artist in (wedge, line, body):
                    ax.draw_artist(artist)
            hits.set_offsets(col_xy[col_t <= t])
            clock.set_text(f"t = {t:5.1f} s")
            ax.draw_artist(hits)
            ax.draw_artist(clock)
            encoder.stdin.write(fig.canvas.buffer_rgba())
        encoder.stdin.close()
    except BrokenPipeError:
        pass  # ffmpeg quit: its own message follows
    if encoder.wait() != 0:
        raise ToolError(f"ffmpeg failed on {out}: {encoder.stderr.read().decode(errors='replace').strip()}")
    plt.close(fig)
    return out


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dir", help="folder holding mpcde-log analyze's tables")
    parser.add_argument("--video", action="store_true", help="render DIR/run.mp4 instead of the plots")
    args = parser.parse_args()
    run = Run(args.dir)
    written = [video(run)] if args.video else [top_view(run), distance_yaw(run)]
    for path in written:
        print(f"wrote {path}")


if __name__ == "__main__":
    run_main("plot_run.py", main)
