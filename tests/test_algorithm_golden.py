"""Golden digests: every reading runs bit for bit as it did before the algorithm was gathered
into one module (issue 27). Each case is a small trial (3 episodes x 5,000 steps, seed 11);
its digest is a sha256 over every array the trial records. The same cases run on the explorer
alone too, against a toy world (the sensors bin the integral of the actuator signals), where
every discard reading acts within 4 x 3,000 steps. The digests were computed on the
code before the refactor (commit 9978dc4) and pasted here: a change to any of them means a
reading no longer runs as it did."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from sandbox.algorithm import Explorer
from sandbox.experiment import run_trial
from sandbox.params import preset
from sandbox.readings import DISCARDS, Discard

SEED, RESETS, STEPS = 11, 3, 5_000


class Student(Discard):
    """A student's own rule (notebook 03's task): judged at once, out below 0.2 from play 2."""

    when = "play"

    def drops(self, j, w, grace_plays, k):
        return j.judged >= 2 and j.w_i < 0.2


def digest(result) -> str:
    """sha256 over the trial's arrays, dtype and shape included, in a fixed order."""
    h = hashlib.sha256()
    arrays = [result.discoveries, result.initial_bins, result.poses, result.box_travel,
              result.box_wall_distance, result.ui_size, result.lineage,
              np.array([result.n_discarded, len(result.fragments)], dtype=np.int64)]
    for f in result.fragments:
        arrays += [f["actions"], np.array([f["id"], f["u"], f["v"], f["plays"], f["born_step"]],
                                          dtype=np.int64)]
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def toy_run(params, discard=None, episodes=4, steps=3_000, seed=5) -> Explorer:
    """The explorer alone on a toy world of 2 sensors x 12 values: s = the bin of
    (6, 6) + 0.05 * the running sum of the actions played since the reset."""
    ex = Explorer(params, n_sensors=2, n_values=12, rng=np.random.default_rng(seed),
                  max_episode_steps=steps, discard=discard)
    for _ in range(episodes):
        pos = np.zeros(2)
        ex.start_episode(np.array([6, 6]))
        while ex.episode_step < steps:
            actions = ex.next_piece().actions[:steps - ex.episode_step]
            path = pos + np.cumsum(actions * 0.05, axis=0)
            pos = path[-1]
            ex.observe((np.clip(np.floor(path + 6), 0, 11) + 1).astype(np.int64))
    return ex


def toy_discards(params, discard=None) -> int:
    return len(toy_run(params, discard).discarded)


def toy_digest(params, discard=None) -> str:
    """sha256 over every I_i's numbers and actions, U_I, the discards, D_m and n_d."""
    ex = toy_run(params, discard)
    h = hashlib.sha256()
    for f in ex.all_fragments:
        h.update(np.array([f.id, f.born_step, f.u, f.v, f.plays, f.judged, f.discarded_step,
                           f.parent, *f.mark], dtype=np.int64).tobytes())
        h.update(np.ascontiguousarray(f.actions).tobytes())
    h.update(np.array([f.id for f in ex.fragments] + [-1] + [f.id for f in ex.discarded]).tobytes())
    h.update(ex.histogram.tobytes())
    h.update(np.array([ex.n_discovered, ex.total_steps, ex.n_episodes]).tobytes())
    return h.hexdigest()


def _cases():
    """name -> (config, discard object or None)."""
    cases = {name: (preset(name), None) for name in ("A", "A'", "random")}
    for name in ("never", "literal", "after_window", "after_plays", "birth_credit", "base_rate",
                 "lifetime_rate", "window_rate", "noise_rate"):
        cases[f"discard={name}"] = (preset("A", discard=name), None)
    for name in ("base_rate", "lifetime_rate", "window_rate", "noise_rate"):  # discards happen
        cases[f"discard={name} k=0.5"] = (preset("A", discard=name, base_rate_k=0.5), None)
    cases["discard=literal w=0.6"] = (preset("A", discard="literal", w=0.6), None)
    cases["discard=birth_credit w=0.1"] = (preset("A", discard="birth_credit", w=0.1), None)
    cases["discard=after_plays w=0.05"] = (preset("A", discard="after_plays", w=0.05), None)
    for time_base in ("periods", "seconds", "steps"):
        for coefficients in ("symmetric", "positive"):
            cases[f"eq14 {time_base}-{coefficients}"] = (
                preset("A", time_base=time_base, coefficients=coefficients, base_rate_k=0.5), None)
    cases["random periods-positive"] = (preset("random", time_base="periods",
                                               coefficients="positive"), None)
    cases["object base_rate k=0.5"] = (preset("A", base_rate_k=0.5), DISCARDS["base_rate"])
    cases["object A's own"] = (preset("A", base_rate_k=0.5), DISCARDS["lifetime_rate"])
    cases["object student"] = (preset("A"), Student())
    return cases


CASES = _cases()

GOLDEN = {
    'A': '85b931f50aec87ba7503aed864fd09f16f0a42cc35fefa8ac127803373c9b4ef',
    "A'": '9640c88c57bfd3ab250662ee0360bd72e03b792d15cc1efbcfceaf92d01a77fe',
    'discard=after_plays': '6ad9b415100bb81d8b2cd0e852639ca69067f797bf8ce9b0e4fdf0f4ee8f3c17',
    'discard=after_plays w=0.05': '6ad9b415100bb81d8b2cd0e852639ca69067f797bf8ce9b0e4fdf0f4ee8f3c17',
    'discard=after_window': 'e41d783f11d59bab80a5e292f9b161d8dc4d2c93a73474c8755bf16a12975679',
    'discard=base_rate': '7ca014e9972ee183b3219c1de0407c23d4725b2631b77b8f9ff3fdeda67c958a',
    'discard=base_rate k=0.5': 'e41d783f11d59bab80a5e292f9b161d8dc4d2c93a73474c8755bf16a12975679',
    'discard=birth_credit': '275dc75edd498b79a1d7dfd1923fe90cad83218b5224e1e6a9569155d36871db',
    'discard=birth_credit w=0.1': '925cee1f7b00b347fb8e9583f69804d0a3e4ef0a342dd37dfc70cfd0ffed64f3',
    'discard=lifetime_rate': '85b931f50aec87ba7503aed864fd09f16f0a42cc35fefa8ac127803373c9b4ef',
    'discard=lifetime_rate k=0.5': '85b931f50aec87ba7503aed864fd09f16f0a42cc35fefa8ac127803373c9b4ef',
    'discard=literal': '9640c88c57bfd3ab250662ee0360bd72e03b792d15cc1efbcfceaf92d01a77fe',
    'discard=literal w=0.6': '488be5d263553e58da6b039181b7d7ef8931da311431ff1c25b9cc1f0dd9d186',
    'discard=never': '9640c88c57bfd3ab250662ee0360bd72e03b792d15cc1efbcfceaf92d01a77fe',
    'discard=noise_rate': 'd8e3143c645179376a7902207b7f8a55f651e5ca2bd7c82c20634c11c67fef0f',
    'discard=noise_rate k=0.5': 'd8e3143c645179376a7902207b7f8a55f651e5ca2bd7c82c20634c11c67fef0f',
    'discard=window_rate': '7ca014e9972ee183b3219c1de0407c23d4725b2631b77b8f9ff3fdeda67c958a',
    'discard=window_rate k=0.5': 'e41d783f11d59bab80a5e292f9b161d8dc4d2c93a73474c8755bf16a12975679',
    'eq14 periods-positive': '198d91209a9994c5ba1424923b1f1daf4b626eda962df724cdf398ecdcef810a',
    'eq14 periods-symmetric': '080b6f0abc325ada15986401dc05490065cd82c13f8fa0a0dd2f2a84300f1211',
    'eq14 seconds-positive': 'bc0a251d4a417f4fadc0eca721e24a5237d328271be5e2dde81f63e8c4b38ae9',
    'eq14 seconds-symmetric': '85b931f50aec87ba7503aed864fd09f16f0a42cc35fefa8ac127803373c9b4ef',
    'eq14 steps-positive': '5d5000c12882a246f50bba6fe15f90573de4a7a1bb32d02175943eb730b01400',
    'eq14 steps-symmetric': '36eec1c85da2a20970b95703a7ecf8196903b9da820eb6367e29b45132fc1247',
    "object A's own": '85b931f50aec87ba7503aed864fd09f16f0a42cc35fefa8ac127803373c9b4ef',
    'object base_rate k=0.5': 'e41d783f11d59bab80a5e292f9b161d8dc4d2c93a73474c8755bf16a12975679',
    'object student': 'c4c5c8110eb825c84e42ec55af3fbc436d413f4ae4ffe1e5546050fa129ccb1b',
    'random': '9c8b124a22c989a39050ffe9a43e944bb457a57d0af32e69db647cd83737a833',
    'random periods-positive': 'f162299b48804108869ef1eb29a547b760d25ba0d6e1f1364c632bde500399a5',
}
TOY_GOLDEN = {
    'A': '7580b2d477602d162da7d1ede2ee9efaf7e471fc781dcb4c3d7e67323bc84286',
    "A'": '31058aad6b3e172de39ad5f675062ded1b64069500379fa1a76c1309cacb22d4',
    'discard=after_plays': '1bfe9ba3bf63e2f82d64dab80e97a9fda568251463839467ff61b08b5df6f760',
    'discard=after_plays w=0.05': '32bd91644b03759a613da3ac9129c76eefedd05475219b627bb20e5bd98f3de1',
    'discard=after_window': '2368c58c5899b2c79cdffe28bc8833f37bf9e0c6f03ce02566b92642aac4e656',
    'discard=base_rate': '10a551b21b116ae1dc849242c3f2cd81006a1632bb2674e93fbf20a937850d3a',
    'discard=base_rate k=0.5': '1ac3f6bee34ddc683d8fd17201af0a9e616c713365af7397f155630cf121fdd1',
    'discard=birth_credit': 'bdc810414ae15aef3b9d825618e7d58051e4562d61bd17e4475292af7c5dab77',
    'discard=birth_credit w=0.1': 'abc4c95ccd0396bdb9e79a416ba401b25415b719406dc0c0c3126c51eb50834e',
    'discard=lifetime_rate': '7580b2d477602d162da7d1ede2ee9efaf7e471fc781dcb4c3d7e67323bc84286',
    'discard=lifetime_rate k=0.5': '8addaa0bc909cfcff70efc76b355662fd2b04b0d646281857e38596b16946bf6',
    'discard=literal': '9509aecc0a7e2f3886d2788b75d9ce9cb8bbb575cd29a8bd2403a0ddaa310081',
    'discard=literal w=0.6': '3fb3d229efab6cd58028d7a795f6cb61c5b144bfc39550fba24ec2a770798ed3',
    'discard=never': '31058aad6b3e172de39ad5f675062ded1b64069500379fa1a76c1309cacb22d4',
    'discard=noise_rate': '52194dff48e40969fd53229c18a49ac402e7ca3c70fd8d98ac0720be8c639149',
    'discard=noise_rate k=0.5': '8888c220e6c5cca3cb082a2ef495ce2f708a5b8103832825e3c18cb57c4c781f',
    'discard=window_rate': '10a551b21b116ae1dc849242c3f2cd81006a1632bb2674e93fbf20a937850d3a',
    'discard=window_rate k=0.5': '1ac3f6bee34ddc683d8fd17201af0a9e616c713365af7397f155630cf121fdd1',
    'eq14 periods-positive': 'df39f86a92df810595c06f963c3fbdab758873381dec020d8f4d1aa883afa2e0',
    'eq14 periods-symmetric': '0611e76e753de06ce732e8662a7eca471acaf1f7cfc69af60c718f91b14c65bb',
    'eq14 seconds-positive': '22ec3a862669a4d099c3a0179517517f70a1867e6996727a217f7a758eda6d03',
    'eq14 seconds-symmetric': '8addaa0bc909cfcff70efc76b355662fd2b04b0d646281857e38596b16946bf6',
    'eq14 steps-positive': '37f55209a7c977af480bb8ba7850ce610182a210d16618f2bea543572621ebe4',
    'eq14 steps-symmetric': '6ab0a61c45c4efbd11941d5456a5bfc560c66d976b38a4e522761531f8049795',
    "object A's own": '8addaa0bc909cfcff70efc76b355662fd2b04b0d646281857e38596b16946bf6',
    'object base_rate k=0.5': '1ac3f6bee34ddc683d8fd17201af0a9e616c713365af7397f155630cf121fdd1',
    'object student': 'e8d44143b1f1c2a5c39b498411e8f40f075512b181c3843e79baf82dedeca437',
    'random': '7ea4d17c4a6f7da1b9a3b6822d62dfcf2e84fdd417716c6f59b06873dee17d15',
    'random periods-positive': '54a4b2aec83178877b7b22947d34644386cf9189d62ceefcb371dd8e6ceec409',
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_reading_runs_as_before(name):
    config, discard = CASES[name]
    result = run_trial(config, SEED, resets=RESETS, steps_per_reset=STEPS, discard=discard)
    assert digest(result) == GOLDEN[name]


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_reading_runs_as_before_on_the_explorer_alone(name):
    config, discard = CASES[name]
    assert toy_digest(config, discard) == TOY_GOLDEN[name]


def test_the_golden_cases_discard_something():
    """The digests guard the discard rules only if the rules act in these small runs: A's own
    rule drops fragments in the trial, and every reading but those that never drop at w = 0
    drops some on the toy world."""
    assert run_trial(preset("A"), SEED, resets=RESETS, steps_per_reset=STEPS).n_discarded > 0
    for name in ("after_window", "after_plays", "base_rate", "lifetime_rate", "window_rate",
                 "noise_rate"):
        assert toy_discards(*CASES[f"discard={name}"]) > 0, name
    assert toy_discards(*CASES["discard=never"]) == toy_discards(*CASES["discard=literal"]) == 0
    assert toy_discards(*CASES["discard=literal w=0.6"]) > 0
    assert toy_discards(*CASES["object student"]) > 0
