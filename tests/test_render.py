"""Tests of ``sandbox.render``: the artists sit where the poses say, animations and GIFs have
the frames they promise, pictures show the robot where it is (Figs 4a, 4b, 5 of the paper).

Expected geometry is computed here from ``WorldParams`` (rectangle corners of a pose, pixel of a
point), never read back from the module under test.

Run:  python -m pytest tests/test_render.py -q
"""

from __future__ import annotations

import base64
import math
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.animation import AbstractMovieWriter  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from PIL import Image  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # so plain `pytest` works too

from sandbox import render  # noqa: E402
from sandbox.episodes import from_rest, start_state  # noqa: E402
from sandbox.experiment import record_episode  # noqa: E402
from sandbox.world import World, WorldParams  # noqa: E402

P = WorldParams()
L = P.field_size


@pytest.fixture(scope="module")
def record():
    return record_episode("A", seed=0, steps=200)


@pytest.fixture(scope="module")
def record_with_extraction():
    """Long enough for Algorithm A to extract and then play an I_i (checked in the test)."""
    return record_episode("A", seed=1, steps=1100)


def _view(**kwargs):
    fig = Figure()
    ax = fig.add_subplot()
    return ax, render.WorldView(ax, P, **kwargs)


def _same_points(a, b, atol=1e-9):
    """The two (4, 2) corner sets are equal as sets (order-free)."""
    a, b = np.asarray(a)[:4], np.asarray(b)
    key = lambda p: np.lexsort((p[:, 1].round(6), p[:, 0].round(6)))  # noqa: E731
    np.testing.assert_allclose(a[key(a)], b[key(b)], atol=atol)


START_BOXES = np.array([[2.0, 8.0, 0.0], [5.0, 2.0, 0.0], [8.0, 5.0, 0.0]])


# ----------------------------------------------------------------------------- WorldView
def test_robot_patch_is_the_pose_rectangle_turned_90_degrees():
    """Heading pi/2 (north): the 0.5 m length lies along y, the 0.4 m width along x."""
    ax, view = _view()
    x, y = 3.0, 7.0
    view.update((x, y, math.pi / 2), START_BOXES)
    hl, hw = P.robot_length / 2, P.robot_width / 2
    _same_points(view.robot.get_xy(), [(x - hw, y + hl), (x + hw, y + hl),
                                       (x - hw, y - hl), (x + hw, y - hl)])
    # Facing north, the left wheel is on the west side, the right wheel on the east side.
    left, right = (np.asarray(w.get_xy())[:4].mean(axis=0) for w in view.wheels)
    np.testing.assert_allclose(left, (x - P.wheel_track / 2, y), atol=1e-9)
    np.testing.assert_allclose(right, (x + P.wheel_track / 2, y), atol=1e-9)
    # The heading marker is in front of the centre (north of it).
    assert np.asarray(view.heading.get_xy())[:3, 1].min() > y


def test_robot_patch_follows_an_arbitrary_pose():
    ax, view = _view()
    x, y, a = 6.5, 2.5, 0.3
    view.update((x, y, a), START_BOXES)
    c, s = math.cos(a), math.sin(a)
    hl, hw = P.robot_length / 2, P.robot_width / 2
    expected = [(x + c * u - s * v, y + s * u + c * v) for u in (-hl, hl) for v in (-hw, hw)]
    _same_points(view.robot.get_xy(), expected)


def test_box_patches_and_labels_follow_the_box_poses():
    """A box turned by 45 degrees has its corners on the axes through its centre."""
    ax, view = _view()
    boxes = np.array([[2.0, 3.0, math.pi / 4], [7.0, 7.0, 0.0], [4.0, 8.5, math.pi / 2]])
    view.update((5.0, 5.0, 0.0), boxes)
    d = P.box_size / math.sqrt(2)
    _same_points(view.boxes[0].get_xy(), [(2 - d, 3), (2 + d, 3), (2, 3 - d), (2, 3 + d)])
    h = P.box_size / 2
    for patch in view.boxes[1:]:
        pts = np.asarray(patch.get_xy())[:4]
        np.testing.assert_allclose(pts.max(axis=0) - pts.min(axis=0), (2 * h, 2 * h), atol=1e-9)
    for label, (bx, by, _) in zip(view.box_labels, boxes):
        assert label.get_position() == pytest.approx((bx, by))
        assert label.get_text() in "123"
    assert [lab.get_text() for lab in view.box_labels] == ["1", "2", "3"]
    # Each box has its own colour.
    assert len({tuple(b.get_facecolor()) for b in view.boxes}) == 3


def test_lit_regions_are_exactly_the_sensor_values():
    ax, view = _view()
    view.update((5, 5, 0), START_BOXES, sensors=(4, 7, 2))
    assert view.lit == (2, 4, 7)
    for r, patch in view.regions.items():
        expected = render.LIT_COLOUR if r in (2, 4, 7) else render.FIELD_COLOUR
        assert patch.get_facecolor()[:3] == pytest.approx(expected), r
    # Two boxes in one region light one region; the others go dark again.
    view.update((5, 5, 0), START_BOXES, sensors=(9, 9, 1))
    assert view.lit == (1, 9)
    assert view.regions[4].get_facecolor()[:3] == pytest.approx(render.FIELD_COLOUR)


def test_without_sensors_the_regions_come_from_the_box_centres_keypad_order():
    """Box at the north-west -> region 1, south-east -> 9 (1 2 3 is the north row)."""
    ax, view = _view()
    view.update((5, 5, 0), [[1.0, 9.0], [9.0, 1.0], [5.0, 5.0]])
    assert view.lit == (1, 5, 9)
    assert view.sensor_caption.get_text() == "s(t) = (1, 9, 5)"


def test_update_adds_no_artists():
    ax, view = _view(trail_steps=5)
    counts = lambda: (len(ax.patches), len(ax.lines), len(ax.texts), len(ax.collections))  # noqa: E731
    before = counts()
    rng = np.random.default_rng(1)
    for k in range(6):
        view.update((*rng.uniform(1, 9, 2), rng.uniform(-3, 3)), START_BOXES,
                    sensors=rng.integers(1, 10, 3), source=int(rng.integers(-1, 4)),
                    trail_xy=rng.uniform(0, 10, (k, 2)) if k % 2 else None, time_s=0.02 * k)
    assert counts() == before


def test_trail_memory_keeps_the_last_trail_steps_positions():
    ax, view = _view(trail_steps=3)
    for k in range(5):
        view.update((1.0 + k, 2.0, 0.0), START_BOXES)
    np.testing.assert_allclose(view.trail.get_xdata(), [3.0, 4.0, 5.0])
    # An explicit trail wins over the memory.
    view.update((5.0, 2.0, 0.0), START_BOXES, trail_xy=[[0.5, 0.5], [1.0, 1.5]])
    np.testing.assert_allclose(view.trail.get_ydata(), [0.5, 1.5])


def test_caption_names_the_piece_in_its_colour():
    ax, view = _view()
    view.update((5, 5, 0), START_BOXES, source=-1, time_s=12.34)
    assert view.piece_caption.get_text() == "random fragment f_rnd"
    random_colour = view.piece_caption.get_bbox_patch().get_facecolor()
    assert "t =  12.34 s" in view.caption.get_text()
    view.update((5, 5, 0), START_BOXES, source=3)
    assert view.piece_caption.get_text() == "extracted fragment I_3"
    assert view.piece_caption.get_bbox_patch().get_facecolor() != random_colour


# ----------------------------------------------------------------------------- animations
class _RobotRecorder(AbstractMovieWriter):
    """A movie writer that keeps, per grabbed frame, the centre of the figure's robot patch."""

    def setup(self, fig, outfile, dpi=None):
        super().setup(fig, outfile, dpi)
        self.centres = []

    def grab_frame(self, **savefig_kwargs):
        (robot,) = [p for ax in self.fig.axes for p in ax.patches if p.get_gid() == "robot"]
        self.centres.append(np.asarray(robot.get_xy())[:4].mean(axis=0))

    def finish(self):
        pass


@pytest.mark.parametrize("start, stop, every", [(0, None, 5), (7, 123, 10), (190, 200, 3)])
def test_animate_frame_f_shows_step_start_plus_f_every(record, tmp_path, start, stop, every):
    anim = render.animate(record, every=every, start=start, stop=stop)
    writer = _RobotRecorder(fps=20)
    anim.save(str(tmp_path / "unused"), writer=writer)
    end = len(record.actions) if stop is None else stop
    assert len(writer.centres) == math.ceil((end - start) / every)
    for f, centre in enumerate(writer.centres):
        np.testing.assert_allclose(centre, record.robot[start + f * every, :2], atol=1e-9)


def test_animate_rejects_an_empty_range(record):
    with pytest.raises(ValueError, match="start"):
        render.animate(record, start=150, stop=150)
    with pytest.raises(ValueError, match="every"):
        render.animate(record, every=0)


def test_to_jshtml_embeds_every_frame(record):
    html = render.to_jshtml(render.animate(record, every=5, stop=20, dpi=40))
    assert "<script" in html
    assert html.count("data:image/png;base64") == 4


def test_to_jshtml_needs_no_network(record):
    """matplotlib's player links Font Awesome from a CDN; ours draws its icons inline."""
    html = render.to_jshtml(render.animate(record, every=5, stop=20, dpi=40))
    code = re.sub(r'data:image/png;base64,[^"]*', "", html).lower()
    for remote in ("font-awesome", "<link", "http:", "https:", 'class="fa'):
        assert remote not in code
    buttons = re.findall(r"<button[^>]*>(.*?)</button>", html, flags=re.S)
    assert len(buttons) == 9
    assert all(b.strip().startswith("<svg") and b.strip().endswith("</svg>") for b in buttons)
    assert len({b for b in buttons}) == 9  # nine different icons
    assert html.count("data:image/png;base64") == 4  # the frames are still all there


def test_gif_html_embeds_the_gif(record, tmp_path):
    path = render.save_gif(record, tmp_path / "a.gif", every=50, dpi=30)
    data = path.read_bytes()
    for given in (data, path, str(path)):
        html = render.gif_html(given)._repr_html_()
        src = re.fullmatch(r'<img src="data:image/gif;base64,([^"]+)" alt="[^"]*" style="[^"]*">',
                           html)
        assert src is not None, html[:80]
        assert base64.b64decode(src.group(1)) == data
    with pytest.raises(ValueError, match="GIF"):
        render.gif_html(b"\x89PNG\r\n\x1a\n")


# ----------------------------------------------------------------------------- GIF files
@pytest.mark.parametrize("every, start, stop", [(5, 0, None), (1, 20, 60)])
def test_save_gif_has_exactly_the_requested_frames(record, tmp_path, every, start, stop):
    path = render.save_gif(record, tmp_path / "ep.gif", every=every, start=start, stop=stop, dpi=40)
    assert path == tmp_path / "ep.gif"
    with Image.open(path) as im:
        assert im.format == "GIF" and im.is_animated
        assert im.n_frames == len(range(start, stop or len(record.actions), every))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ep.gif"]  # no temp file left


def test_save_gif_failure_leaves_neither_file_nor_temp(record, tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(Image.Image, "save", broken)
    with pytest.raises(OSError, match="disk full"):
        render.save_gif(record, tmp_path / "ep.gif", stop=20, dpi=40)
    assert list(tmp_path.iterdir()) == []


def test_save_gif_frame_shows_the_robot_colour(record, tmp_path):
    """The GIF palette keeps the robot's red (first frame: robot near the centre)."""
    path = render.save_gif(record, tmp_path / "ep.gif", every=50, dpi=60)
    with Image.open(path) as im:
        rgb = np.asarray(im.convert("RGB")).reshape(-1, 3).astype(int)
    robot = np.array(render.ROBOT_COLOUR) * 255
    assert (np.abs(rgb - robot).max(axis=1) <= 8).sum() > 20


def _from_rest(fragments, params=WorldParams()):
    """Play the fragments from rest the way a caller does (render itself plays nothing)."""
    world = World(params, sample_every=1)
    return [from_rest(world, np.asarray(a, dtype=float)) for a in fragments]


def test_fragment_gif_frame_count(tmp_path):
    """Frames = sum_k (card + ceil(l_k / every) + pause): a title card before each fragment,
    a pause after it."""
    fragments = [np.full((12, 2), 0.8), np.tile([[-0.5, 0.5]], (7, 1)), np.zeros((5, 2))]
    played = _from_rest(fragments)
    path = render.fragment_gif(played, fragments, tmp_path / "f.gif", every=3, pause=4, dpi=40,
                               labels=["forward", "turn left", "stand still"], card=2)
    with Image.open(path) as im:
        assert im.n_frames == (4 + 3 + 2) + 4 * 3 + 2 * 3
    path = render.fragment_gif(played[:2], fragments[:2], tmp_path / "g.gif", pause=0, card=0,
                               dpi=40)
    with Image.open(path) as im:
        assert im.n_frames == 12 + 7
    path = render.fragment_gif(played[:1], fragments[:1], tmp_path / "h.gif", dpi=40)
    with Image.open(path) as im:
        assert im.n_frames == 16 + 12 + 10  # the default card and pause
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.gif", "g.gif", "h.gif"]


def test_fragment_gif_zooms_to_every_pose_of_the_robot():
    """The zoom is the square around every robot position, 0.45 m beyond them, at least 2 m
    wide, inside the drawn floor; a fragment crossing the field widens it."""
    short = _from_rest([np.full((50, 2), 0.8), np.tile([[-0.5, 0.5]], (30, 1))])
    x0, x1, y0, y1 = render.zoom_box([p.path for p in short], P)
    xy = np.concatenate([p.path[:, :2] for p in short])
    assert x1 - x0 == pytest.approx(y1 - y0)
    assert x1 - x0 == pytest.approx(max(2.0, (xy.max(0) - xy.min(0)).max() + 0.9))
    assert (xy.min(0) - (x0, y0)).min() >= 0.45 - 1e-9 and ((x1, y1) - xy.max(0)).min() >= 0.45 - 1e-9
    far = _from_rest([np.full((400, 2), 1.0)])  # 8 s flat out: into the east wall
    x0, x1, y0, y1 = render.zoom_box([far[0].path], P)
    assert x1 - x0 > 4.0 and x1 <= L + 0.3 + 1e-9


def test_pair_counters_count_the_window_by_hand(record_with_extraction):
    """new s(t) found and the share from U_I between two steps, against the record itself."""
    record = record_with_extraction
    d, step = record.discoveries, len(record.actions) - 1
    assert len(d) and (record.source >= 0).any(), "the test needs a discovery and an I_i played"
    found, share = render.pair_counters(record, 0, step)
    assert found == len(d) and share == pytest.approx(np.mean(record.source >= 0))
    assert render.pair_counters(record, int(d[0]) + 1, step)[0] == len(d) - 1
    assert render.pair_counters(record, 0, int(d[0]))[0] == 1
    first_played = int(np.flatnonzero(record.source >= 0)[0])
    assert render.pair_counters(record, 0, first_played - 1)[1] == 0.0
    assert render.pair_counters(record, first_played, first_played)[1] == 1.0


def test_pair_gif_has_one_frame_per_every_steps_of_the_window(record, tmp_path):
    path = render.save_pair_gif([record, record], ["one", "two"], tmp_path / "p.gif", start=10,
                                stop=70, every=15, dpi=30)
    with Image.open(path) as im:
        assert im.n_frames == 4 and im.size == (round(10.4 * 30), round(6.0 * 30))
    with pytest.raises(ValueError, match="two records"):
        render.save_pair_gif([record], ["one"], tmp_path / "q.gif", start=0, stop=5)


def test_fragment_gif_draws_only_what_was_played(tmp_path, monkeypatch):
    """render.fragment_gif runs no physics: with World.run broken it still draws; and
    gifs.fragments_gif (plays, then draws) gives the same bytes as playing here first."""
    from sandbox import gifs

    fragments = [np.full((6, 2), 0.8), np.tile([[-0.5, 0.5]], (4, 1))]
    played = _from_rest(fragments)
    gifs.fragments_gif(fragments, tmp_path / "played.gif", pause=2, dpi=40)

    def no_physics(*args, **kwargs):
        raise AssertionError("render played the world")

    monkeypatch.setattr(World, "run", no_physics)
    monkeypatch.setattr(World, "__init__", no_physics)  # nor builds one (not even for a pose)
    render.fragment_gif(played, fragments, tmp_path / "drawn.gif", pause=2, dpi=40)
    assert (tmp_path / "drawn.gif").read_bytes() == (tmp_path / "played.gif").read_bytes()


def test_the_transfer_policy_gif_is_written_by_the_one_writer(tmp_path, monkeypatch):
    """studies.transfer.figures.policy_gif goes through render.movie.GifFrames: one frame per
    ``every`` steps ending on the last step, int(1000 / fps) ms each, the last held 1.5 s."""
    from PIL import Image

    from sandbox.experiment import record_episode
    from sandbox.render.movie import GifFrames
    from sandbox.studies.transfer.figures import policy_gif

    saved = []
    save = GifFrames.save
    monkeypatch.setattr(GifFrames, "save", lambda self, path, fps: saved.append(fps) or save(self, path, fps))
    record = record_episode("A", 3, steps=60)
    path = policy_gif(record, [0] * 60, ["forward"], "a title", tmp_path / "p.gif", dpi=30)
    assert saved == [15]
    with Image.open(path) as gif:
        durations = []
        for k in range(gif.n_frames):
            gif.seek(k)
            durations.append(gif.info["duration"])
    # 60 steps, every 5: steps 4, 9, ..., 59; a GIF keeps centiseconds (int(1000 / 15) = 66 ms: 6 cs)
    assert durations == [60] * 11 + [1500]


def test_fragment_gif_validates_its_input(tmp_path):
    from sandbox import gifs

    one = [np.zeros((3, 2))]
    with pytest.raises(ValueError, match="labels"):
        render.fragment_gif(_from_rest(one), one, tmp_path / "f.gif", labels=["a", "b"])
    with pytest.raises(ValueError, match="at least one"):
        render.fragment_gif([], [], tmp_path / "f.gif")
    with pytest.raises(ValueError, match="one FromRest per fragment"):
        render.fragment_gif(_from_rest(one), one * 2, tmp_path / "f.gif")
    with pytest.raises(ValueError, match="one FromRest per fragment"):
        render.fragment_gif(_from_rest(one), [np.zeros((4, 2))], tmp_path / "f.gif")
    with pytest.raises(ValueError, match="actions"):
        gifs.fragments_gif([np.full((3, 2), 2.0)], tmp_path / "f.gif")  # out of [-1, 1]
    assert not list(tmp_path.iterdir())


# ----------------------------------------------------------------------------- RGB arrays
def _pixel(x, y, size):
    """(row, col) of world point (x, y) in a render_rgb picture: [-m, L + m]^2, north up."""
    span = L + 2 * render.MARGIN_M
    col = (x + render.MARGIN_M) / span * size
    row = (1 - (y + render.MARGIN_M) / span) * size
    return int(row), int(col)


FAR_BOXES = np.array([[1.0, 1.0, 0.0], [9.0, 1.0, 0.0], [9.0, 9.0, 0.0]])


@pytest.mark.parametrize("size", [400, 333, 64])
def test_render_rgb_shape_and_type(size):
    img = render.render_rgb(P, (5.0, 5.0, 0.0), FAR_BOXES, size_px=size)
    assert img.shape == (size, size, 3) and img.dtype == np.uint8


def test_render_rgb_draws_the_robot_where_it_is():
    size = 400
    robot = np.array(render.ROBOT_COLOUR) * 255
    field = np.array(render.FIELD_COLOUR) * 255
    at_centre = render.render_rgb(P, (5.0, 5.0, 0.0), FAR_BOXES, size_px=size).astype(int)
    np.testing.assert_allclose(at_centre[_pixel(5.0, 5.0, size)], robot, atol=2)
    # Moved to the north-west (2, 8): red there, near the top of the picture; floor at the centre.
    moved = render.render_rgb(P, (2.0, 8.0, 0.0), FAR_BOXES, size_px=size).astype(int)
    row, col = _pixel(2.0, 8.0, size)
    assert row < size / 3 and col < size / 3
    np.testing.assert_allclose(moved[row, col], robot, atol=2)
    assert np.abs(moved[_pixel(5.0, 5.0, size)] - robot).max() > 50
    np.testing.assert_allclose(moved[_pixel(5.6, 5.6, size)], field, atol=2)
    # Boxes in their own colours, and the images differ only around the two robot positions.
    for (bx, by, _), colour in zip(FAR_BOXES, render.BOX_COLOURS):
        np.testing.assert_allclose(moved[_pixel(bx + 0.1, by + 0.1, size)], np.array(colour) * 255,
                                   atol=2)
    rows, cols = np.nonzero(np.abs(moved - at_centre).max(axis=2) > 0)
    points = np.column_stack([cols, rows]) / size * (L + 2 * render.MARGIN_M) - render.MARGIN_M
    points[:, 1] = L - points[:, 1]  # image rows run south
    near = lambda c: np.hypot(*(points - c).T) < 0.6  # noqa: E731 (robot half-diagonal 0.32 m)
    assert (near((5.0, 5.0)) | near((2.0, 8.0))).all()


def test_rgb_renderer_reuses_its_figure_and_agrees_with_render_rgb():
    renderer = render.RgbRenderer(P, 120)
    a = renderer((3.0, 3.0, 1.0), FAR_BOXES)
    renderer((7.0, 6.0, -1.0), FAR_BOXES, sensors=(1, 2, 3))  # another state in between
    b = renderer((3.0, 3.0, 1.0), FAR_BOXES)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, render.render_rgb(P, (3.0, 3.0, 1.0), FAR_BOXES, size_px=120))


# ----------------------------------------------------------------------------- Figs 4a, 4b, 5
def _texts(fig):
    return [t.get_text() for t in fig.findobj(matplotlib.text.Text)]


def test_environment_figure_shows_the_field_size_in_metres():
    fig = render.environment_figure()
    assert isinstance(fig, Figure)
    texts = _texts(fig)
    assert "10 m" in texts
    assert any(f"{P.box_size:g} m" == t for t in texts)
    assert any(f"r = {P.box_start_radius:g} m" == t for t in texts)
    # The labels follow the parameters, not a picture of the default world.
    small = WorldParams(field_size=8.0)
    assert "8 m" in _texts(render.environment_figure(small))
    fig.savefig(Path("/dev/null"), format="png")  # renders


def test_regions_figure_numbers_the_nine_regions_and_notes_s0():
    fig = render.regions_figure()
    texts = _texts(fig)
    for r in range(1, 10):
        assert str(r) in texts
    s0 = World(P).reset()
    assert tuple(s0) == (5, 5, 5)
    assert any("s(0) = (5, 5, 5)" in t for t in texts)
    # Region 1 is the north-west one: its number is above and left of region 9's.
    ax = fig.axes[0]
    pos = {t.get_text(): t.get_position() for t in ax.texts if (t.get_gid() or "").startswith("region")}
    assert pos["1"][1] > pos["9"][1] and pos["1"][0] < pos["9"][0]


def test_start_state_is_the_reset_state_of_the_world():
    start = start_state(P)
    world = World(P)
    np.testing.assert_array_equal(start.robot, world.robot_pose())
    np.testing.assert_array_equal(start.boxes[:, :2], world.box_positions())
    np.testing.assert_array_equal(start.boxes[:, 2], world.box_angles())
    assert tuple(start.sensors) == (5, 5, 5) and start.boxes.shape == (P.n_boxes, 3)
    distances = np.hypot(*(start.boxes[:, :2] - start.robot[:2]).T)
    np.testing.assert_allclose(distances, P.box_start_radius)  # "placed around it"


def test_figs_4a_and_4b_draw_the_start_state_handed_in_and_build_no_world(monkeypatch):
    start = start_state(P)
    moved = start._replace(robot=np.array([3.0, 7.0, 0.5]), sensors=np.array([1, 2, 3]))

    def no_world(*args, **kwargs):
        raise AssertionError("render built a World")

    monkeypatch.setattr(World, "__init__", no_world)
    field = render.environment_figure(P, moved).axes[0]
    (robot,) = [a for a in field.patches if a.get_gid() == "robot"]
    c, s, hl, hw = math.cos(0.5), math.sin(0.5), P.robot_length / 2, P.robot_width / 2
    _same_points(robot.get_xy(), [(3.0 + c * u - s * v, 7.0 + s * u + c * v)
                                  for u in (-hl, hl) for v in (-hw, hw)])
    texts = _texts(render.regions_figure(P, moved))
    assert any("s(0) = (1, 2, 3)" in t for t in texts)


def test_frame_figure_caption_tells_time_sensors_and_piece(record_with_extraction):
    rec = record_with_extraction
    played = np.nonzero(rec.source >= 0)[0]
    assert len(played), "the record should play an extracted fragment"
    for step in (int(played[0]), 10):
        fig = render.frame_figure(rec, step)
        texts = _texts(fig)
        assert any(f"{(step + 1) * rec.dt:.2f} s" in t for t in texts)
        assert any("s(t) = (" + ", ".join(map(str, rec.sensors[step])) + ")" in t for t in texts)
        assert render.piece_label(int(rec.source[step])) in texts
        (robot,) = [p for p in fig.axes[0].patches if p.get_gid() == "robot"]
        np.testing.assert_allclose(np.asarray(robot.get_xy())[:4].mean(axis=0), rec.robot[step, :2])
    assert "extracted fragment I_" in render.piece_label(int(rec.source[played[0]]))


def test_palette_is_distinct():
    colours = [render.ROBOT_COLOUR, *render.BOX_COLOURS, render.FIELD_COLOUR, render.WALL_COLOUR]
    rgb = np.array([to_rgb(c) for c in colours])
    gaps = np.abs(rgb[:, None] - rgb[None]).max(axis=2) + np.eye(len(rgb))
    assert gaps.min() > 0.2
