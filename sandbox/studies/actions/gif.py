"""The GIF of a base action set (``BaseActionSet``, ``sets.py``): each base action's
representative fragment played from the start pose, one after another, through the one front
door for GIFs of fragments, ``gifs.fragments_gif`` (played with ``episodes.play_from_rest``,
drawn by ``render.fragment_gif``)."""

from __future__ import annotations

from pathlib import Path

from ...effects import empty_field
from ...world import WorldParams
from .sets import BaseActionSet

__all__ = ["action_set_gif"]


def action_set_gif(action_set: BaseActionSet, path, *, max_actions: int | None = None,
                   every: int = 1, fps: int = 20, dpi: float = 70.0) -> Path:
    """A GIF playing the first ``max_actions`` (default all) base actions' representatives,
    labelled with name, share of the credit v_i (eq 18) and plays, in the first source's
    measuring world (``empty_field()`` if the set names none); ``every`` steps of 0.02 s per
    frame. ValueError if the set is empty."""
    from ...gifs import fragments_gif  # matplotlib only when a GIF is asked for

    chosen = list(action_set)[:max_actions]
    if not chosen:
        raise ValueError("the base action set is empty: nothing to play")
    world = (WorldParams.from_dict(action_set.sources[0]["measured_in"]) if action_set.sources
             else empty_field())
    labels = [f"base action {k}/{len(chosen)}: {b.name} "
              f"({100 * b.credit_share:.0f}% of credit, {b.plays} plays)" for k, b in enumerate(chosen, 1)]
    return fragments_gif([b.actions for b in chosen], path, params=world, labels=labels,
                         every=every, fps=fps, dpi=dpi)
