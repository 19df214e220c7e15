"""Shared fixtures: one quick reproduction and one quick claims run per test session, in one
folder (reproduce, fidelity and the notebooks read them).

Nothing of ``sandbox`` is imported here at import time: every test file loads this module, and
``tests/test_algorithm.py`` must run where pymunk and matplotlib cannot be imported
(tests/test_house_rules.py), so the upper floors are imported inside the fixture.
"""

import pytest


@pytest.fixture(scope="session")
def quick_reproduction(tmp_path_factory):
    """``reproduce --scale quick``, ``claims --scale quick`` and ``claims --protocol 2 --scale
    quick`` into a temporary folder, made once (claims.json beside summary.json, as in
    figures/); ``protocol1_claims``: claims.json as protocol 1 left it."""
    import json

    from sandbox.studies.protocols import plan_claims, plan_protocol2, run_claims, run_protocol2
    from sandbox.reproduce import reproduce

    out = tmp_path_factory.mktemp("quick-figures")
    result = reproduce("quick", out, workers=2)
    result.claims = run_claims(plan_claims("quick", out, None, workers=2))
    result.protocol1_claims = json.loads((out / "claims.json").read_text())
    result.claims = run_protocol2(plan_protocol2("quick", out, None, workers=2))
    return result
