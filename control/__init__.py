"""Control: the digital hydraulic drive simulator and the paper's controllers and experiments.

Rooms (one concept a module):

* :mod:`control.components` -- the drive's physical components, one a module with its equation: orifice
  (eq. 1), valve armature, pump and DC motor, pressure switch, accumulator, actuator p(V), tank.
* :mod:`control.laws` -- the control laws: model-based choice, switching law with dead band (eq. 2), PI
  with anti-windup, Kalman update.
* :mod:`control.plant` -- the drive assembled: ``params`` (``DriveParams``, ``ValveTiming``: SI, paper
  defaults, validation), ``loop`` (the compiled fixed-step loop, numba), ``drive`` (``Drive``: a plant
  advanced in chunks), ``batch`` (Monte Carlo over plant variants, serial or Dask), ``reference`` (an
  independent solve_ivp solution of the same equations, no shared code).
* :mod:`control.controllers` -- ``mbc`` (model-based open-loop pressure control, the chirp reference),
  ``modulation`` (the switching controller's valve schedules), ``position`` (switching and PI-cascade
  position control with a camera ``sensor`` hook) and its compiled ``position_kernel``, ``fusion`` (Kalman
  fusion of delayed vision and the pressure-model estimate).
* :mod:`control.models` -- what the drive acts on and measures with: ``actuator`` (p(V) and tip maps, the
  paper's linear C_A or design.json), ``payload`` (a tip payload by the elastica of :mod:`actuator_design`),
  ``hysteresis`` (Prandtl-Ishlinskii operator and its NNLS identification), ``sensors`` (pressure sensor).
* :mod:`control.formats` -- ``designfile`` (the drive's actuator from design.json), ``logfile`` (logs with
  their provenance).
* :mod:`control.identify` -- least-squares Kv_HP / Kv_LP (and the initial state) from a log, 95 % intervals.
* :mod:`control.scenarios` -- the paper's experiments, one module a scenario, a registry of their names and
  ``run_scenario(name, design=None, duration_s=None, **options)``.
* :mod:`control.statistics` -- ``repeats`` (position control over many runs: seeds, targets) and
  ``findings`` (what reproduces the paper's position errors).
* :mod:`control.warmup` -- ``warm_up()``: compile every kernel once per process.
* :mod:`control.cli` -- ``hea control simulate|identify|batch``.
"""
