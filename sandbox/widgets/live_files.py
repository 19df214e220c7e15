"""Where the grid panel's live run writes, and what its exported GIF is called and says:
``runs/grid-panel/`` of the repository (never figures/), a name from the run it shows
(r_r, l_u, seed), and a caption strip above every frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import PIL.Image
import PIL.ImageSequence
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..notebook import find_repo_root
from ..render.movie import GifFrames

LIVE_DPI = 80  # the live animation: 528 x 448 px, its 8-9 pt counters about 11 px high


def live_gif_name(r_r: float, l_u: int, seed: int) -> str:
    """The exported GIF's file name, from the run it shows."""
    return f"live_A_rr{r_r:g}_lu{l_u}_seed{seed}.gif"


_CAPTION_PX = 22  # the caption strip over the GIF: 10 pt at 80 dpi, about 11 px high


def _captioned_gif(source: Path, path: Path, caption: str, fps: int = 20) -> Path:
    """``source`` (a GIF) with a strip holding ``caption`` above every frame, written
    atomically to ``path`` with one palette for all frames (``render.GifFrames``)."""
    with PIL.Image.open(source) as gif:
        width = gif.size[0]
        fig = Figure(figsize=(width / LIVE_DPI, _CAPTION_PX / LIVE_DPI), dpi=LIVE_DPI)
        canvas = FigureCanvasAgg(fig)
        fig.text(0.5, 0.5, caption, ha="center", va="center", fontsize=10)
        canvas.draw()
        strip = np.asarray(canvas.buffer_rgba())[..., :3]
        frames = GifFrames()
        for frame in PIL.ImageSequence.Iterator(gif):
            frames.add(np.vstack([strip, np.asarray(frame.convert("RGB"))]))
    return frames.save(path, fps)


def _shown_path(path: Path) -> str:
    """``path`` relative to the repository when it lies inside it (no machine's absolute path)."""
    root = runs_folder().parent.parent
    try:
        return str(Path(path).resolve().relative_to(root.resolve()))
    except ValueError:
        return str(path)


def runs_folder() -> Path:
    """The repository's runs/grid-panel (absolute; /runs/ is git-ignored): the repository is
    the folder holding pyproject.toml above this package (an editable install), else above
    the working folder."""
    package = Path(__file__).resolve().parent.parent
    root = find_repo_root(package)
    if not (root / "pyproject.toml").is_file():
        root = find_repo_root()
    return root / "runs" / "grid-panel"


def _check_outside_figures(path: Path) -> None:
    """The repository's figures/ holds the paper-scale results only (figures/MANIFEST.json)."""
    figures = (find_repo_root() / "figures").resolve()
    if Path(path).resolve().is_relative_to(figures):
        raise ValueError(f"live results go under runs/, not into {figures}: got {str(path)!r}")
