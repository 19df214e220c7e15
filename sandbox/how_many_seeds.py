"""The 1/3/10/30-seed lesson, kept at its old import path (``from sandbox import
how_many_seeds``, notebooks 00 and 06). Its code lives in ``sandbox/widgets/seeds.py``."""

from .widgets.seeds import SEED_COUNTS, compare_by_seeds, final_rates, seeds_figure, seeds_markdown

__all__ = ["SEED_COUNTS", "final_rates", "compare_by_seeds", "seeds_figure", "seeds_markdown"]
