"""Drawing the world: Figs 4a, 4b and 5 of section 3.1, and RGB pictures of a state.

This module only draws. It takes poses that the world produced (the reset state:
``episodes.start_state``) or a recorded episode (``episodes.EpisodeRecord``); it builds no
world and never decides physics or algorithm behaviour.
Everything is plain matplotlib artists on a ``Figure`` (no pyplot state): ``WorldView``
creates the artists of one top-down view once and ``WorldView.update`` moves them.

Coordinates are the world's: metres, the field [0, L] x [0, L], x east, y north, headings in
radians counter-clockwise from east; regions numbered like a phone keypad, 1 2 3 on the north
row (``world.region_of``). Artists carry a ``gid`` ("robot", "box1", "region5", "trail", ...).
RGB arrays are grabbed by blitting (``canvas.Blitter``): the static layer is drawn once and again
only when the lit regions change; per frame only the moving artists are drawn over it.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon, Rectangle
from matplotlib.transforms import offset_copy

from ..episodes import EpisodeRecord, StartState, start_state
from ..world import WorldParams, region_of
from .canvas import Blitter, new_figure
from .palette import (BACKGROUND_COLOUR, BOX_COLOURS, FIELD_COLOUR, GRID_COLOUR, HEADING_COLOUR,
                      LIT_COLOUR, LIT_NUMBER_COLOUR, MARGIN_M, NUMBER_COLOUR, ON_PATCH_COLOUR,
                      RANDOM_PIECE_COLOUR, ROBOT_COLOUR, ROBOT_EDGE, TEXT_COLOUR, TRAIL_COLOUR,
                      WALL_COLOUR, WALL_M, WHEEL_COLOUR, WHEEL_WIDTH_M, piece_colour)

__all__ = ["WorldView", "WheelBars", "RgbRenderer", "environment_figure", "regions_figure",
           "frame_figure", "render_rgb", "piece_label", "piece_colour"]

DIMENSIONS_MARGIN_M = 1.1  # m of floor shown around the field when Fig 4a's dimensions are drawn

# ----------------------------------------------------------------------------- small helpers
def _corners(x: float, y: float, angle: float, length: float, width: float,
             local=None) -> np.ndarray:
    """(4, 2) world corners (m) of a length x width rectangle centred at (x, y), turned by angle.

    Corner order in the body frame: front-left, rear-left, rear-right, front-right.
    ``local`` shifts the rectangle's centre in the body frame (m), e.g. to a wheel.
    """
    lx, ly = (0.0, 0.0) if local is None else local
    pts = np.array([[+length / 2, +width / 2], [-length / 2, +width / 2],
                    [-length / 2, -width / 2], [+length / 2, -width / 2]]) + (lx, ly)
    return _to_world(pts, x, y, angle)


def _to_world(pts: np.ndarray, x: float, y: float, angle: float) -> np.ndarray:
    """Body-frame points (n, 2) -> world points (n, 2) for a body at (x, y) with this angle."""
    c, s = math.cos(angle), math.sin(angle)
    return pts @ np.array([[c, s], [-s, c]]) + (x, y)


def piece_label(source: int) -> str:
    """Name of the piece being played: -1 is a random f_rnd piece, else extracted I_<id>."""
    return "random fragment f_rnd" if source < 0 else f"extracted fragment I_{source}"


# ----------------------------------------------------------------------------- the view
class WorldView:
    """Artists for one top-down view of the world; ``update()`` moves them (no clearing).

    Args:
        ax: the matplotlib Axes to draw into (its limits and aspect are set here).
        params: the world's constants (field size, robot and box sizes, regions).
        show_regions: draw the 3 x 3 sensor regions; the ones holding a box light up.
        show_region_numbers: draw each region's keypad number 1..9 in its north-west corner
            (the centre of region 5 is where the robot starts).
        dimensions: a reset state (``episodes.start_state``): draw the dimensions of Fig 4a
            in metres at it, in two groups of artists in ``self.dimensions``: "field" (sides,
            walls) and "objects" (robot and box sizes, start radius; readable on a zoom of the
            centre). None: no dimensions.
        trail_steps: if > 0 and ``update`` is given no ``trail_xy``, the view keeps the last
            ``trail_steps`` robot positions it was shown and draws them as the trail.
        show_caption: draw the caption above the field (time, s(t), which piece is playing).
        show_boxes: draw the boxes (``fragment_gif`` hides them).
        show_axes: metre ticks and axis labels; False gives a bare picture (``render_rgb``).
    """

    def __init__(self, ax, params: WorldParams = WorldParams(), *, show_regions=True,
                 show_region_numbers=True, dimensions: StartState | None = None, trail_steps=0,
                 show_caption=True, show_boxes=True, show_axes=True):
        self.ax, self.params = ax, params
        self.show_regions = show_regions
        self._set_up_axes(DIMENSIONS_MARGIN_M if dimensions is not None else MARGIN_M, show_axes)
        # Static background: floor, regions with numbers, walls.
        self._draw_floor_and_regions(show_regions, show_region_numbers, show_axes)
        self._draw_walls()
        # Moving parts: trail, boxes, robot (with wheels and heading marker), captions.
        self._make_trail_and_boxes(show_boxes)
        self._make_robot()
        self._make_captions(show_caption)
        self.show_boxes = show_boxes
        self.lit: tuple[int, ...] = ()  # regions currently highlighted, sorted
        self._trail = deque(maxlen=trail_steps) if trail_steps > 0 else None
        if dimensions is not None:
            self._draw_dimensions(dimensions)

    # ------------------------------------------------------------------ the artists, once
    def _set_up_axes(self, margin: float, show_axes: bool) -> None:
        """Limits (the field and ``margin`` m around it), aspect, metre ticks or none."""
        ax, L = self.ax, self.params.field_size
        ax.set_xlim(-margin, L + margin)
        ax.set_ylim(-margin, L + margin)
        ax.set_aspect("equal", adjustable="box")
        ax.set_facecolor(BACKGROUND_COLOUR)
        if show_axes:
            ticks = np.arange(0.0, L + 1e-9, 2.0 if L >= 6 else 1.0)
            ax.set_xticks(ticks)
            ax.set_yticks(ticks)
            ax.set_xlabel("x (m), east", color=TEXT_COLOUR)
            ax.set_ylabel("y (m), north", color=TEXT_COLOUR)
            ax.tick_params(labelsize=8, colors=TEXT_COLOUR, length=3)
            for spine in ax.spines.values():
                spine.set_visible(False)
        else:
            ax.set_axis_off()

    def _draw_floor_and_regions(self, show_regions: bool, show_region_numbers: bool,
                                show_axes: bool) -> None:
        """The floor, the 3 x 3 regions (``self.regions``) and their keypad numbers
        (``self.region_numbers``)."""
        ax, p, L = self.ax, self.params, self.params.field_size
        ax.add_patch(Rectangle((0, 0), L, L, facecolor=FIELD_COLOUR, edgecolor="none",
                               zorder=0, gid="field"))
        self.regions: dict[int, Rectangle] = {}
        self.region_numbers: dict[int, object] = {}
        n, s = p.regions_per_side, p.region_size
        for row in range(n):  # row 0 is the north row: regions 1, 2, 3
            for col in range(n):
                region = 1 + col + n * row
                x0, y0 = col * s, L - (row + 1) * s
                if show_regions:
                    self.regions[region] = ax.add_patch(Rectangle(
                        (x0, y0), s, s, facecolor=FIELD_COLOUR, edgecolor=GRID_COLOUR,
                        linewidth=0.8, zorder=0.5, gid=f"region{region}"))
                if show_region_numbers:  # in the north-west corner, clear of the start
                    self.region_numbers[region] = ax.text(
                        x0 + 0.08 * s, y0 + 0.92 * s, str(region), ha="left", va="top",
                        fontsize=20 if show_axes else 16, fontweight="bold",
                        color=NUMBER_COLOUR, zorder=0.6, gid=f"region_number{region}")

    def _draw_walls(self) -> None:
        """The four walls, WALL_M thick, outside the field."""
        L = self.params.field_size
        for xy, w, h in [((-WALL_M, -WALL_M), L + 2 * WALL_M, WALL_M),  # south
                         ((-WALL_M, L), L + 2 * WALL_M, WALL_M),  # north
                         ((-WALL_M, 0), WALL_M, L), ((L, 0), WALL_M, L)]:  # west, east
            self.ax.add_patch(Rectangle(xy, w, h, facecolor=WALL_COLOUR, edgecolor="none",
                                        zorder=1, gid="wall"))

    def _make_trail_and_boxes(self, show_boxes: bool) -> None:
        """The robot's trail (``self.trail``) and the boxes with their numbers (``self.boxes``,
        ``self.box_labels``), placed by ``update``."""
        ax = self.ax
        self.trail = Line2D([], [], color=TRAIL_COLOUR, alpha=0.45, linewidth=1.6,
                            solid_capstyle="round", zorder=2, gid="trail")
        ax.add_line(self.trail)
        self.boxes, self.box_labels = [], []
        for i in range(self.params.n_boxes):
            color = BOX_COLOURS[i % len(BOX_COLOURS)]
            patch = Polygon(np.zeros((4, 2)), closed=True, facecolor=color,
                            edgecolor=tuple(0.6 * c for c in color), linewidth=1.0,
                            zorder=3, gid=f"box{i + 1}", visible=show_boxes)
            self.boxes.append(ax.add_patch(patch))
            self.box_labels.append(ax.text(0, 0, str(i + 1), ha="center", va="center",
                                           fontsize=8, fontweight="bold", color=ON_PATCH_COLOUR,
                                           zorder=3.5, gid=f"box_label{i + 1}",
                                           visible=show_boxes))

    def _make_robot(self) -> None:
        """The robot's body, its two wheels and its heading marker, placed by ``update``."""
        ax, p = self.ax, self.params
        self.robot = ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, facecolor=ROBOT_COLOUR,
                                          edgecolor=ROBOT_EDGE, linewidth=1.0, zorder=4,
                                          gid="robot"))
        self.wheels = [ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, facecolor=WHEEL_COLOUR,
                                            edgecolor="none", zorder=4.2, gid=f"wheel_{side}"))
                       for side in ("left", "right")]
        self.heading = ax.add_patch(Polygon(np.zeros((3, 2)), closed=True, facecolor=HEADING_COLOUR,
                                            edgecolor="none", zorder=4.4, gid="heading"))
        # Heading marker: a white arrowhead in the front half (the centre stays robot-coloured).
        front = p.robot_length / 2
        self._arrow_local = np.array([[front - 0.03, 0.0],
                                      [front * 0.25, +0.22 * p.robot_width],
                                      [front * 0.25, -0.22 * p.robot_width]])

    def _make_captions(self, show_caption: bool) -> None:
        """Above the field: the time (changes every frame), then s(t) (changes rarely: static
        layer), and on the right the badge of the piece playing."""
        ax = self.ax
        caption = dict(va="bottom", fontsize=9, color=TEXT_COLOUR, family="monospace",
                       visible=show_caption)
        self.caption = ax.text(0.0, 1.015, "", transform=ax.transAxes, ha="left", gid="caption",
                               **caption)
        self._after_time = offset_copy(ax.transAxes, fig=ax.figure, x=84, units="points")
        self.sensor_caption = ax.text(0.0, 1.015, "", transform=ax.transAxes, ha="left",
                                      gid="sensor_caption", **caption)
        self.piece_caption = ax.text(1.0, 1.015, "", transform=ax.transAxes, ha="right",
                                     va="bottom", fontsize=8.5, color=ON_PATCH_COLOUR,
                                     fontweight="bold", gid="piece_caption", visible=show_caption,
                                     bbox=dict(boxstyle="round,pad=0.3", facecolor=RANDOM_PIECE_COLOUR,
                                               edgecolor="none"))

    def fit_captions(self) -> None:
        """Place s(t) after the time again for the caption's font size (after it changed,
        e.g. by ``text.make_readable``): 84 pt at 9 pt."""
        self._after_time = offset_copy(self.ax.transAxes, fig=self.ax.figure,
                                       x=84 * self.caption.get_fontsize() / 9, units="points")

    # ------------------------------------------------------------------ per frame
    def update(self, robot_pose, box_poses, *, sensors=None, source=None, trail_xy=None,
               time_s=None) -> list:
        """Move the artists to a new state; return the artists that may have changed.

        Args:
            robot_pose: (x, y, heading) of the robot, m, m, rad.
            box_poses: (n_boxes, 2 or 3) box centres (m) and angles (rad, 0 if missing).
            sensors: s(t), the region of each box (1..9); None reads it off the box centres
                with the world's own rule (``world.region_of``).
            source: the piece playing, -1 for f_rnd, else the id i of I_i (None: no badge).
            trail_xy: (j, 2) recent robot positions (m), oldest first; None uses the view's
                own memory of ``trail_steps`` positions (empty if trail_steps = 0).
            time_s: the time shown in the caption, s (None: not shown).
        """
        p = self.params
        x, y, heading = (float(v) for v in robot_pose)
        self.robot.set_xy(_corners(x, y, heading, p.robot_length, p.robot_width))
        for wheel, side in zip(self.wheels, (+1, -1)):  # left wheel at +track/2 (body frame y)
            wheel.set_xy(_corners(x, y, heading, 2 * p.wheel_radius, WHEEL_WIDTH_M,
                                  local=(0.0, side * p.wheel_track / 2)))
        self.heading.set_xy(_to_world(self._arrow_local, x, y, heading))

        box_poses = np.asarray(box_poses, dtype=float)
        angles = box_poses[:, 2] if box_poses.shape[1] > 2 else np.zeros(len(box_poses))
        for patch, label, (bx, by), angle in zip(self.boxes, self.box_labels, box_poses[:, :2], angles):
            patch.set_xy(_corners(bx, by, angle, p.box_size, p.box_size))
            label.set_position((bx, by))

        if sensors is None:
            sensors = region_of(box_poses[:, :2], p)
        sensors = tuple(int(s) for s in np.asarray(sensors).ravel())
        self._light(sorted(set(sensors)) if self.show_regions and self.show_boxes else [])

        if trail_xy is None and self._trail is not None:
            self._trail.append((x, y))
            trail_xy = self._trail
        xy = np.asarray(trail_xy if trail_xy is not None else np.zeros((0, 2)), dtype=float)
        self.trail.set_data(xy[:, 0], xy[:, 1])

        self.caption.set_text("" if time_s is None else f"t = {time_s:6.2f} s")
        self.sensor_caption.set_transform(self.ax.transAxes if time_s is None else self._after_time)
        self.sensor_caption.set_text("s(t) = (" + ", ".join(map(str, sensors)) + ")")
        if source is None:
            self.piece_caption.set_text("")
            self.piece_caption.get_bbox_patch().set_visible(False)
        else:
            self.piece_caption.set_text(piece_label(int(source)))
            self.piece_caption.get_bbox_patch().set_visible(True)
            self.piece_caption.get_bbox_patch().set_facecolor(piece_colour(int(source)))
        return self.moving_artists() + [self.sensor_caption, *self.regions.values(),
                                        *self.region_numbers.values()]

    def moving_artists(self) -> list:
        """The artists that change nearly every frame, in drawing order. The lit regions and
        the s(t) caption change rarely and belong to the static layer (see ``static_key``)."""
        return [self.trail, *self.boxes, *self.box_labels, self.robot, *self.wheels,
                self.heading, self.caption, self.piece_caption]

    def static_key(self):
        """Changes whenever the static layer (floor, lit regions, s(t) caption, walls, axes)
        must be redrawn."""
        return self.lit, self.sensor_caption.get_text()

    def _light(self, regions) -> None:
        """Highlight exactly these regions (the others go back to the floor colour)."""
        lit = tuple(regions)
        if lit == self.lit:
            return
        for r, patch in self.regions.items():
            on = r in lit
            patch.set_facecolor(LIT_COLOUR if on else FIELD_COLOUR)
            if r in self.region_numbers:
                self.region_numbers[r].set_color(LIT_NUMBER_COLOUR if on else NUMBER_COLOUR)
        self.lit = lit

    def add_start_outline(self, robot_pose) -> Polygon:
        """A dashed outline of the robot at ``robot_pose`` (static; e.g. the reset pose)."""
        p = self.params
        return self.ax.add_patch(Polygon(_corners(*robot_pose, p.robot_length, p.robot_width),
                                         closed=True, fill=False, edgecolor=ROBOT_EDGE,
                                         linestyle="--", linewidth=1.0, alpha=0.6, zorder=1.5,
                                         gid="start_outline"))

    # ------------------------------------------------------------------ Fig 4a dimensions
    def _draw_dimensions(self, start: StartState) -> None:
        """Static dimension lines and labels of Fig 4a, in metres, at the reset state ``start``.

        Two groups in ``self.dimensions``: "field" (the field's sides, the walls) reads well on
        the whole field, "objects" (robot, boxes, start radius) on a zoom of the centre.
        """
        ax, p, L = self.ax, self.params, self.params.field_size
        robot, boxes = start.robot, start.boxes
        dim = dict(arrowstyle="<->", color=TEXT_COLOUR, linewidth=0.9, shrinkA=0, shrinkB=0)
        note = dict(arrowstyle="-", color=TEXT_COLOUR, linewidth=0.7, shrinkA=1, shrinkB=1)
        text = dict(color=TEXT_COLOUR, zorder=6, clip_on=True)

        def line(a, b, label, at, **kw):  # a dimension line from a to b with its label at `at`
            arrow = ax.annotate("", xy=a, xytext=b, arrowprops=dim, zorder=6)
            return [arrow, ax.text(*at, label, **{**text, **kw})]

        field = line((0, -0.6), (L, -0.6), f"{L:g} m", (L / 2, -0.72), ha="center", va="top",
                     fontsize=10)
        field += line((-0.6, 0), (-0.6, L), f"{L:g} m", (-0.72, L / 2), ha="right",
                      va="center", rotation=90, fontsize=10)
        field.append(ax.text(L, L + 0.2, "walls", ha="right", va="bottom", fontsize=10, **text))

        small = dict(fontsize=8.5)
        x, y, _ = robot
        hl, hw, h = p.robot_length / 2, p.robot_width / 2, p.box_size / 2
        objects = line((x - hl, y + hw + 0.12), (x + hl, y + hw + 0.12), f"{p.robot_length:g} m",
                       (x, y + hw + 0.16), ha="center", va="bottom", **small)
        objects += line((x - hl - 0.12, y - hw), (x - hl - 0.12, y + hw), f"{p.robot_width:g} m",
                        (x - hl - 0.16, y), ha="right", va="center", rotation=90, **small)
        north = boxes[np.argmax(boxes[:, 1]), :2]  # box size above the northernmost box
        objects += line((north[0] - h, north[1] + h + 0.1), (north[0] + h, north[1] + h + 0.1),
                        f"{p.box_size:g} m", (north[0], north[1] + h + 0.14), ha="center",
                        va="bottom", **small)
        sw = boxes[np.argmin(boxes[:, 0] + boxes[:, 1]), :2]  # start radius to the south-west box
        objects.append(ax.annotate("", xy=sw + (0.18, 0.1), xytext=(x, y), zorder=6,
                                   arrowprops=dict(dim, arrowstyle="->", linestyle="--")))
        objects.append(ax.text((x + sw[0]) / 2 - 0.12, (y + sw[1]) / 2 + 0.12,
                               f"r = {p.box_start_radius:g} m", ha="right", va="bottom", **small, **text))
        for label, target, at in [
                (f"robot, {p.robot_mass:g} kg", (x + 0.1, y - 0.1), (x + 0.9, y - 1.25)),
                (f"drive wheels\n{p.max_wheel_torque:g} N m each", (x, y - p.wheel_track / 2),
                 (x - 0.3, y - 1.25)),
                (f"boxes, {p.box_mass:g} kg each", (north[0] + h * 0.8, north[1]), (north[0] + 0.8, north[1] + 0.25)),
                ("heading", (x + hl - 0.05, y), (x + hl + 0.35, y + 0.35))]:
            objects.append(ax.annotate(label, xy=target, xytext=at, ha="left" if at[0] > target[0] else "right",
                                       va="center", arrowprops=note, annotation_clip=True, **small, **text))
        self.dimensions = {"field": field, "objects": objects}


class WheelBars:
    """Two bars showing the wheel commands a_1 (left) and a_2 (right) in [-1, 1] (fractions
    of the top rim speed v_max), with their values, in a small axes of their own. A note
    below them (``note``) is free for the caller (e.g. "new s(t) found: 3")."""

    def __init__(self, ax):
        self.ax = ax
        ax.set_xlim(-0.6, 1.6)
        ax.set_ylim(-1.1, 1.1)
        ax.set_xticks([0, 1], ["a₁\nleft", "a₂\nright"])
        ax.set_yticks([-1, 0, 1])
        ax.tick_params(labelsize=8, colors=TEXT_COLOUR, length=2)
        ax.set_title("wheels", fontsize=9, color=TEXT_COLOUR, pad=16)
        for spine in ("top", "right", "bottom"):
            ax.spines[spine].set_visible(False)
        ax.axhline(0.0, color=GRID_COLOUR, linewidth=0.8)
        self.bars = [ax.add_patch(Rectangle((i - 0.32, 0.0), 0.64, 0.0, facecolor=ROBOT_COLOUR,
                                            edgecolor="none", gid=f"wheel_bar{i + 1}"))
                     for i in range(2)]
        self.values = [ax.text(i, 1.02, "", transform=ax.get_xaxis_transform(), ha="center",
                               va="bottom", fontsize=7.5, color=TEXT_COLOUR, family="monospace",
                               gid=f"wheel_value{i + 1}") for i in range(2)]
        self.note = ax.text(0.5, -0.42, "", transform=ax.transAxes, ha="center", va="top",
                            fontsize=8, color=TEXT_COLOUR, gid="note")

    def fit_values(self) -> None:
        """Place the two values side by side above the bars' middle, right- and left-aligned
        (after their font grew, e.g. by ``text.make_readable``, they would touch)."""
        for text, x, align in zip(self.values, (0.42, 0.58), ("right", "left")):
            text.set_x(x)
            text.set_horizontalalignment(align)

    def update(self, actions) -> list:
        """Show the commands (a_1, a_2) of one step."""
        for bar, text, a in zip(self.bars, self.values, actions):
            bar.set_height(float(a))
            text.set_text(f"{float(a):+.2f}")
        return self.moving_artists()

    def moving_artists(self) -> list:
        """The bars and their values (the note changes rarely: static layer)."""
        return [*self.bars, *self.values]


# ----------------------------------------------------------------------------- frames of an episode
FRAME_SIZE_IN = (6.6, 5.6)  # in, an animation frame: width x height (x dpi = pixels)


def _frame_layout(params: WorldParams, dpi: float = 100, agg: bool = True, **view_kwargs):
    """The animation layout: the field on the left, the wheel bars on the right."""
    fig = new_figure(*FRAME_SIZE_IN, dpi, agg)
    view = WorldView(fig.add_axes((0.10, 0.09, 0.70, 0.80)), params, **view_kwargs)
    bars = WheelBars(fig.add_axes((0.855, 0.34, 0.12, 0.40)))
    return fig, view, bars


class _EpisodeFrames:
    """Draws the frames of an EpisodeRecord: frame f shows record step ``steps[f]``."""

    def __init__(self, record: EpisodeRecord, steps: range, trail_s: float, dpi: float = 100,
                 agg: bool = True):
        self.record, self.steps = record, steps
        self.trail_steps = max(0, int(round(trail_s / record.dt)))
        self.fig, self.view, self.bars = _frame_layout(record.config.world, dpi, agg)
        self._path = np.vstack([np.asarray(record.start_robot, float)[None, :2],
                                record.robot[:, :2]])  # row 0 = the reset pose, row t+1 = step t

    def draw(self, frame: int) -> list:
        return self.show(self.steps[frame])

    def show(self, step: int) -> list:
        """Draw the state after record step ``step`` (time (step + 1) * dt)."""
        r = self.record
        lo = max(0, step + 1 - self.trail_steps)
        changed = self.view.update(r.robot[step], r.boxes[step], sensors=r.sensors[step],
                                   source=int(r.source[step]), trail_xy=self._path[lo:step + 2],
                                   time_s=(step + 1) * r.dt)
        found = int(np.searchsorted(r.discoveries, step, side="right"))
        self.bars.note.set_text(f"new s(t)\nfound: {found}")
        return changed + self.bars.update(r.actions[step])

    def moving_artists(self) -> list:
        return self.view.moving_artists() + self.bars.moving_artists()

    def static_key(self):
        return self.view.static_key(), self.bars.note.get_text()


def frame_figure(record: EpisodeRecord, step: int, *, trail_s: float = 5.0) -> Figure:
    """Fig 5: one frame of the simulation, the state after record step ``step``.

    Shows the robot, the boxes (regions holding a box light up), the robot's trail over the
    last ``trail_s`` seconds, the caption (time (step + 1) * dt in s, s(t), which piece is
    playing) and the two wheel commands.
    """
    if not 0 <= step < len(record.actions):
        raise ValueError(f"step must be in 0..{len(record.actions) - 1}, got {step!r}")
    frames = _EpisodeFrames(record, range(step, step + 1), trail_s)
    frames.show(step)
    return frames.fig


# ----------------------------------------------------------------------------- RGB arrays
class RgbRenderer:
    """Renders states to (size_px, size_px, 3) uint8 arrays, reusing one figure (fast).

    The picture shows the square [-MARGIN_M, L + MARGIN_M]^2 (m) with north at the top
    (row 0) and east on the right, drawn like ``WorldView`` without axes or caption. For one
    picture use ``render_rgb``.
    """

    def __init__(self, params: WorldParams = WorldParams(), size_px: int = 400):
        if not (isinstance(size_px, (int, np.integer)) and size_px >= 16):
            raise ValueError(f"size_px must be an integer >= 16, got {size_px!r}")
        # A 4 x 4 inch figure at size_px / 4 dpi: exactly size_px pixels, and the same
        # drawing (line widths, fonts) at every size.
        self.fig = new_figure(4.0, 4.0, dpi=size_px / 4)
        self.view = WorldView(self.fig.add_axes((0, 0, 1, 1)), params, show_caption=False,
                              show_axes=False)
        self._blitter = Blitter(self.fig, self.view.moving_artists(), self.view.static_key)
        self.size_px = int(size_px)

    def __call__(self, robot_pose, box_poses, *, sensors=None) -> np.ndarray:
        """Picture of one state; arguments as for ``WorldView.update``."""
        self.view.update(robot_pose, box_poses, sensors=sensors)
        return self._blitter.grab()


def render_rgb(params: WorldParams, robot_pose, box_poses, *, sensors=None,
               size_px: int = 400) -> np.ndarray:
    """(size_px, size_px, 3) uint8 picture of one state (see ``RgbRenderer``)."""
    return RgbRenderer(params, size_px)(robot_pose, box_poses, sensors=sensors)


# ----------------------------------------------------------------------------- Figs 4a, 4b
def environment_figure(params: WorldParams = WorldParams(), start: StartState | None = None) -> Figure:
    """Fig 4a: the experimental environment (unit: m) at the reset state.

    Left, the whole field with its walls and side lengths; right, a zoom of the centre with
    the robot (facing east), its size, the boxes, their size and their start radius.
    ``start``: the reset state drawn (default ``episodes.start_state(params)``).
    """
    fig = new_figure(11.0, 5.8)
    start = start_state(params) if start is None else start
    robot, boxes, sensors = start
    ax_field = fig.add_axes((0.06, 0.08, 0.42, 0.82))
    ax_zoom = fig.add_axes((0.55, 0.08, 0.42, 0.82))
    for ax, group, title in [(ax_field, "objects", "Experimental environment (unit: m)"),
                             (ax_zoom, "field", "Centre of the field at the start (unit: m)")]:
        view = WorldView(ax, params, show_regions=False, show_region_numbers=False,
                         dimensions=start, show_caption=False)
        view.update(robot, boxes, sensors=sensors)
        for artist in view.dimensions[group]:
            artist.set_visible(False)
        ax.set_title(title, fontsize=11, color=TEXT_COLOUR)
    # The zoom: a square around the robot and the boxes, outlined on the whole field.
    c, half = np.array(robot[:2]), params.box_start_radius + params.box_size + 0.5
    ax_zoom.set_xlim(c[0] - half, c[0] + half)
    ax_zoom.set_ylim(c[1] - half, c[1] + half)
    ax_zoom.set_xticks(np.arange(np.ceil(c[0] - half), c[0] + half, 0.5))
    ax_zoom.set_yticks(np.arange(np.ceil(c[1] - half), c[1] + half, 0.5))
    ax_field.add_patch(Rectangle(c - half, 2 * half, 2 * half, fill=False, edgecolor=TEXT_COLOUR,
                                 linestyle=":", linewidth=1.0, zorder=5, gid="zoom_outline"))
    ax_field.text(c[0] + half, c[1] - half - 0.1, "zoom (right)", ha="right", va="top",
                  fontsize=8.5, color=TEXT_COLOUR)
    return fig


def regions_figure(params: WorldParams = WorldParams(), start: StartState | None = None) -> Figure:
    """Fig 4b: the nine sensor regions, numbered like a phone keypad (1 2 3 on the north row).

    The boxes are drawn at the reset state ``start`` (default ``episodes.start_state(params)``);
    their regions light up and s(0) is noted.
    """
    fig = new_figure(6.0, 6.6)
    ax = fig.add_axes((0.11, 0.16, 0.84, 0.76))
    view = WorldView(ax, params, show_caption=False)
    robot, boxes, sensors = start_state(params) if start is None else start
    view.update(robot, boxes, sensors=sensors)
    for number in view.region_numbers.values():
        number.set_fontsize(30)
    edges = np.arange(params.regions_per_side + 1) * params.region_size  # region borders, m
    ax.set_xticks(edges, [f"{e:.3g}" for e in edges])
    ax.set_yticks(edges, [f"{e:.3g}" for e in edges])
    ax.set_title("Sensor regions of the boxes (region side "
                 f"{params.region_size:.2f} m)", fontsize=11, color=TEXT_COLOUR)
    s0 = ", ".join(str(int(s)) for s in sensors)
    fig.text(0.5, 0.065, f"s(0) = ({s0}): box i starts in region s_i.\n"
             "Example from the paper: s(t) = (4, 7, 2) means boxes 1, 2, 3 are in regions 4, 7, 2.",
             ha="center", va="center", fontsize=9.5, color=TEXT_COLOUR, gid="s0_note")
    return fig
