"""The discovered base action set as a product: what each kept fragment I_i does, grouped and named.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, sections 4-5: the robot's extracted
fragments settle on four base actions, "go forward", "go backward", "turn 90 degrees right"
and "turn 90 degrees left". The paper reads them off motion-vector heat maps (Fig 8); this
package reads them off the fragments themselves.

At the end of a trial, U_I holds the extracted action fragments I_i (actuator arrays (l, 2):
per step the left and right wheel command a_1, a_2 in [-1, 1]) with their use u_i, credit v_i
(sec 2.5, eq 18) and plays. Three steps (``effects.py``) turn them into a base action set:

1. measure (``measure_effect``): play each I_i from rest, from the start pose (field centre,
   facing east), in an empty field (``empty_field``: the boxes as far out as ``WorldParams``
   allows), and measure forward and sideways displacement (m), heading change (rad), duration.
2. group (``group_effects``): fragments whose effects are alike form one base action
   (leader clustering in a normalised effect space, explained there).
3. name (``name_effect``): "forward 1.2 m", "turn left 88°", "arc left 0.6 m / 45°", ...

``sets.py``: ``base_action_set(results)`` does all three for one or more ``TrialResult``; the
result (``BaseActionSet``) saves to and loads from JSON exactly, actuator arrays included.
``FragmentSet`` is the one fragment-set type (named actuator arrays) that gym.py and
the transfer study's learners play; ``BaseActionSet.fragment_set()`` and ``FragmentSet.of`` make one.
``trials.py``: the trials read by ``python -m sandbox actions``, its output path; ``gif.py``: the GIF::

    python -m sandbox run --algorithm A --resets 20 --out runs/A
    python -m sandbox actions --from runs/A --out runs/A/actions.json
"""

from ...effects import (ActionSetParams, Effect, empty_field, group_effects, measure_effect,
                      measure_effects, name_effect)
from .sets import BaseAction, BaseActionSet, FragmentSet, base_action_set, format_table
from .gif import action_set_gif
from .trials import check_out, load_trials, trial_files

__all__ = ["ActionSetParams", "Effect", "BaseAction", "BaseActionSet", "FragmentSet", "empty_field",
           "measure_effect", "measure_effects", "group_effects", "name_effect",
           "base_action_set", "format_table", "trial_files", "load_trials", "check_out",
           "action_set_gif"]
