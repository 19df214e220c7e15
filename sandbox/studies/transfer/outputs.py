"""What ``python -m sandbox transfer`` writes into its folder (docs/transfer.md, section 7).

``transfer_values.npz`` (every run's greedy curve and metrics, ``table.Values``),
``transfer_verdicts.json`` / ``.md`` (``table.verdict_doc``, with the sets), one
``transfer_curves_<task>.png`` and one ``transfer_policy_<task>.gif`` per task. The GIF's run
(the best tabular run of the task: final score, then AUC, then first) is learned again from
its seed, which must give the stored curve bit for bit, and its greedy episode is recorded.
"""

from __future__ import annotations

import json

import numpy as np

from .learner import greedy_action
from ...episodes import record_fragments
from ...experiment import Config
from ...files import atomic_write, atomic_write_text, save_png
from ...params import preset
from .pose_task import PoseTask
from .figures import curves_figure, policy_gif
from .learner import tabular_run
from .table import Values, markdown, verdict_doc

__all__ = ["write_outputs", "best_run", "greedy_episode"]


def best_run(results, task_name: str):
    """(job, run) of the best tabular run of a task: highest final, then AUC, then first."""
    mine = [(j, r) for j, r in results if j.learner == "tabular" and j.task.name == task_name]
    return max(mine, key=lambda jr: (jr[1].final, jr[1].auc, -mine.index(jr)))


def greedy_episode(job, q: np.ndarray):
    """Record the greedy policy of ``q`` on ``job``'s task and set (ties from default_rng(seed)).
    Returns (record, played: fragment index per step, reached)."""
    env = PoseTask(job.task, job.fragment_set, job.grid, sample_every=1)
    rng, chosen = np.random.default_rng(job.seed), []

    def policy(sensor, last):
        chosen.append(greedy_action(q[env.state(sensor)], rng))
        return chosen[-1]

    config = Config(explorer=preset("A"), world=env.params, name=job.set_name)
    record, reached = record_fragments(env.world, job.fragment_set.fragments, policy,
                                       job.task.time_limit_steps, config, goal=env.goal.reached
                                       if env.goal is not None else None)
    ordinal = np.cumsum(record.piece_start) - 1
    return record, [chosen[i] for i in ordinal], reached


def _gif(plan, results, task, log):
    job, run = best_run(results, task.name)
    again, q = tabular_run(PoseTask(job.task, job.fragment_set, job.grid), job.budget,
                           np.random.default_rng(job.seed))
    if not np.array_equal(again.scores, run.scores):
        raise RuntimeError(f"the run for {task.name}'s GIF did not repeat its stored curve")
    record, played, reached = greedy_episode(job, q)
    source = f"source seed {job.source}, " if job.source >= 0 else ""
    title = (f"{task.name}: greedy tabular policy over the set {job.set_name!r}\n"
             f"({source}learning seed {job.seed}; final score {run.final:g}, AUC {run.auc:.2f})")
    path = plan.out / f"transfer_policy_{task.name}.gif"
    policy_gif(record, played, job.fragment_set.labels, title, path, dpi=plan.scale.gif_dpi)
    log(f"{path.name}: {job.set_name}, {source}seed {job.seed}: "
        f"{'reached the goal' if reached else 'no goal'} in {len(record.actions) * record.dt:.1f} s")
    return path, {"task": task.name, "set": job.set_name, "source": int(job.source),
                  "seed": int(job.seed), "reached": bool(reached),
                  "seconds": len(record.actions) * record.dt}


def write_outputs(plan, sets, results, log=print):
    """Write every output of the study into ``plan.out``; returns (paths, verdict document)."""
    sc = plan.scale
    values = Values.of(results)
    files = [atomic_write(plan.out / "transfer_values.npz",
                          lambda f: np.savez_compressed(f, **values.arrays()))]
    doc = verdict_doc(values, sc.tasks, sc.source_seeds, sc.spec)
    doc["scale"] = sc.name
    doc["tasks"] = {t.name: {**t.to_dict(), "words": t.words} for t in sc.tasks}
    doc["sets"] = [{"name": n, "source": int(s), "labels": [] if fs is None else list(fs.labels)}
                   for (n, s), fs in sets.items()]
    doc["runs"] = {"stored": len(results), "wall_s": float(sum(r.wall_s for _, r in results))}
    gifs = []
    for task in sc.tasks:
        fig = curves_figure(values, task)
        files.append(save_png(fig, plan.out / f"transfer_curves_{task.name}.png", dpi=100))
        path, about = _gif(plan, results, task, log)
        files.append(path)
        gifs.append(about)
    doc["policy_gifs"] = gifs
    files.append(atomic_write_text(plan.out / "transfer_verdicts.json", json.dumps(doc, indent=1)))
    files.append(atomic_write_text(plan.out / "transfer_verdicts.md", markdown(doc)))
    log(markdown(doc))
    return files, doc
