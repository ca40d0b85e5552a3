"""The paper's experiments (Sections III-C and IV) as scenarios: one module a scenario, by name.

* :mod:`control.scenarios.registry` -- the names (``SCENARIOS``) and the module of each.
* :mod:`control.scenarios.run` -- ``run_scenario(name, design=None, duration_s=None, **options)``.
* :mod:`control.scenarios.common` -- ``ScenarioResult``, the tick, the duration check, the actuator.
* :mod:`control.scenarios.pressure` -- what the pressure scenarios share (run, figures, plot).
* one module a scenario: :mod:`~control.scenarios.chirp`, :mod:`~control.scenarios.chirp_mismatch`,
  :mod:`~control.scenarios.position`, :mod:`~control.scenarios.loaded`,
  :mod:`~control.scenarios.hysteresis`, :mod:`~control.scenarios.cascade`, :mod:`~control.scenarios.fusion`.
"""
