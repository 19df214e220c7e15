"""What a teacher reads beside each task of the notebooks: its level, the reasoning the answer
rests on, and the misconceptions to expect (the course pack's teacher copies show them).

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

__all__ = ["LEVELS", "Note", "NOTES", "notes_markdown"]

LEVELS = ("warm-up", "core", "extension")


@dataclass(frozen=True)
class Note:
    """What a teacher reads beside a task: its level (LEVELS), the reasoning the answer rests
    on, and the misconceptions to expect."""

    level: str
    reasoning: str
    misconceptions: tuple[str, ...]


def _n(level, reasoning, *misconceptions) -> Note:
    return Note(level, reasoning, tuple(misconceptions))


NOTES: MappingProxyType = MappingProxyType({
    "00.1": _n("warm-up", "r_s counts bins found of 729; the difference is told with its 95 % interval over ten trials.",
               "A bigger gap than the paper's means a better algorithm (it means a different world and reading).",
               "Twice the bins means twice the learning (new values get rarer as the histogram fills)."),
    "00.2": _n("core", "Each extra seed narrows the interval roughly as 1/√n; a large effect is clear at the rule's minimum of 3 seeds, a small one needs many more.",
               "One run of each is enough when the curves look far apart.",
               "A bootstrap of two trials gives a trustworthy interval (it is far too narrow)."),
    "00.3": _n("core", "Compare cells by the interval of each difference with the best; two intervals that overlap can still hide a clear difference.",
               "Overlapping intervals mean no difference.", "The highest mean is the best setting (it may not be clearly ahead)."),
    "00.4": _n("extension", "A claim tested on seeds nobody used: the student's own replication, told by a t interval.",
               "A new run that disagrees in sign refutes the claim (check its interval first).",
               "Ten episodes behave like two hundred (A's lead grows with time)."),
    "01.1": _n("warm-up", "Discoveries are rare and get rarer as D_m fills: most steps find nothing new.",
               "The robot finds something new every few seconds.", "Episode 200 finds as much as episode 1."),
    "01.2": _n("core", "Boxes reach the walls in most episodes only if the world lets them travel: R2 of the protocol turns the paper's reset reason into a number.",
               "Every push moves a box far.", "The paper's world and ours are the same (the paper leaves most of it open)."),
    "01.3": _n("extension", "A 5-line experiment: counts per episode of one new seed, set beside the stored means.",
               "One seed's episode count is the rate (it scatters from 0 to a dozen)."),
    "02.1": _n("warm-up", "The paper's Random keeps within ±90°; ours turns more, and the protocol could find no world that keeps it there (C4b).",
               "A share above 0.5 proves the paper's Random (0.5 is only the even spread)."),
    "02.2": _n("core", "Eq 14's fragments are nearly constant over 0.2-1 s, so straight runs are common even for Random; each trial is compared with 8.3 %, with an interval.",
               "Random means no preferred direction.", "A peak in the heat map must come from learning."),
    "02.3": _n("extension", "Changing eq 14's time base changes how smoothly a wheel moves from step to step, not how often it saturates: the reading of t is a choice with consequences for motion.",
               "The time base is a detail that cannot matter.", "Saturation is what makes the difference (it hardly changes)."),
    "03.1": _n("warm-up", "base_rate judges late fragments against the rich early rate, so it empties U_I; lifetime_rate compares like with like.",
               "Discarding more always helps.", "An empty U_I means the algorithm failed to learn anything (it learned and then threw it away)."),
    "03.2": _n("core", "Without discards one early lineage keeps being chosen and credited (lock-in); the answer compares ten trials each with an interval.",
               "A′ keeps more variety because it keeps everything."),
    "03.3": _n("extension", "The student writes a reading (a Discard subclass), runs it beside lifetime_rate on three paired seeds and reads a t interval.",
               "A higher mean on three seeds shows the reading is better.", "A rule that discards nothing is a new reading (it is A′)."),
    "04.1": _n("warm-up", "Table 2's order is a claim about spreads; ten trials estimate a standard deviation poorly, and the registered test decides.",
               "A wider band in Fig 7 proves a larger spread (bands of ten trials scatter themselves)."),
    "04.2": _n("core", "A − A′ is small against trial scatter, so it needs most of the 30 seeds before the t interval stays above 0.",
               "Ten trials, as in the paper, settle any comparison.", "Not clear yet means no difference."),
    "04.3": _n("core", "With r_r = 1 every piece is f_rnd: A extracts but never replays, so it behaves like Random.",
               "r_r = 1 means 'always replay' (it means always random)."),
    "04.4": _n("extension", "The student's own test of eq 22's first step on new seeds: expect 'no difference at this size' or 'cannot tell'.",
               "A small run that shows no lead refutes A > A′ (it cannot detect a lead this small)."),
    "05.1": _n("warm-up", "A's heat map is read by the share within ±15° of each direction; forward dominates, and the next share is compared trial by trial.",
               "Four peaks appear as in Fig 8a because the paper says so."),
    "05.2": _n("core", "Fig 10's claim that turns appear from the second quarter is compared quarter by quarter on the same trials, then the registered C5.",
               "Comparing two quarters' pooled tables is enough (the same trials must be paired)."),
    "05.3": _n("extension", "A 5-line experiment on one new seed: heat-map shares of A and Random side by side.",
               "One short run's heat map shows A's learned motions (one seed of 5 episodes scatters)."),
    "06.1": _n("warm-up", "'About the same' is a claim of equivalence: it needs the interval of the difference inside ±0.03, not merely overlapping curves.",
               "Curves that touch are level.", "No clear difference means the two are the same."),
    "06.2": _n("core", "A large effect shows at the rule's minimum of 3 seeds; below that the rule says it cannot tell.",
               "Two seeds that agree are enough.", "One seed's sign is the effect's sign."),
    "06.3": _n("core", "The best cell is compared with each other by the interval of the difference (from the two cells' intervals), not by overlap.",
               "Overlapping intervals mean no difference.", "The grid's best r_r is the paper's 0.3 because the paper says so."),
    "06.4": _n("extension", "The student's replication of r_r = 0.3 against 0.7 on new seeds at 10 episodes.",
               "A short run behaves like the 50-episode claims stage."),
    "07.1": _n("warm-up", "Shares in the four directions at each t′, compared on the same trials (paired).",
               "Structure at t′ = 50 proves the paper's explanation (a forward ridge shows at every t′)."),
    "07.2": _n("core", "C7's structure index S(t′) at 50 against each other t′, Holm over three: the registered test.",
               "A visible ridge at 50 is enough to hold."),
    "07.3": _n("extension", "If the explanation held, doubling l_u would move the structure to t′ = 100; the stored grid cell l_u = 100 answers it.",
               "Changing l_u cannot change the motions."),
    "09.1": _n("warm-up", "No candidate world met R1: the frozen world is the closest that meets R2 and R3, so every claim is tested on a Random unlike the paper's.",
               "The world was tuned until A won (it was chosen on Random alone, before A ran)."),
    "09.2": _n("core", "Changing A's reading changed C1 and C6: a verdict can hang on a choice the text leaves open.",
               "A verdict that changed was wrong before (each is right for its reading)."),
    "09.3": _n("core", "A lead that shows on 30 seeds need not show on 10: a map cell decides less, and a small effect goes either way on few seeds.",
               "The map contradicts the decisive test (it has a third of the trials and no interval)."),
    "09.4": _n("extension", "Equivalence needs the interval inside the margin: three seeds give a t interval far wider than ±0.03.",
               "An interval that includes 0 shows the two are level."),
})


def notes_markdown(task: str) -> str:
    """Markdown of a task's teacher note (``NOTES``): level, reasoning, misconceptions."""
    note = NOTES[task]
    return "\n".join([f"**Teacher's note to task {task.split('.')[-1]}** ({note.level}). {note.reasoning}", "",
                      "Misconceptions to expect:", *[f"- {m}" for m in note.misconceptions]])
