"""Every conformance case (tests/rig/conformance.py) on every device implementation."""

from __future__ import annotations

import pytest

from tests.rig.conformance import CASES, IMPLEMENTATIONS, Harness


@pytest.mark.parametrize("impl", sorted(IMPLEMENTATIONS))
@pytest.mark.parametrize("case", sorted(CASES))
def test_case(case, impl):
    CASES[case](Harness(IMPLEMENTATIONS[impl]))
