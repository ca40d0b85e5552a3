"""Control: the digital hydraulic drive simulator and the paper's controllers and experiments.

Modules (one concept each):

* :mod:`control.components` -- the drive's physical components, one a module with its equation: orifice
  (eq. 1), valve armature, pump and DC motor, pressure switch, accumulator, actuator p(V), tank.
* :mod:`control.laws` -- the control laws: model-based choice, switching law with dead band (eq. 2), PI
  with anti-windup, Kalman update.
* :mod:`control.params` -- ``DriveParams`` / ``ValveTiming`` (SI, paper defaults, validation).
* :mod:`control.actuator`, :mod:`control.designfile`, :mod:`control.payload` -- p(V) and tip maps (paper
  linear C_A or design.json), a tip payload by the elastica of :mod:`actuator_design`.
* :mod:`control.hysteresis` -- Prandtl-Ishlinskii operator and its NNLS identification.
* :mod:`control.plant` -- the components assembled into the compiled fixed-step loop (numba), batch kernel.
* :mod:`control.simulator` -- ``Drive``: a plant instance advanced in chunks.
* :mod:`control.reference` -- an independent solve_ivp solution of the same equations (no shared code).
* :mod:`control.mbc` -- model-based open-loop pressure control settings, the chirp reference.
* :mod:`control.modulation` -- the named valve modulation schedules of the switching controller.
* :mod:`control.position` -- switching and PI-cascade position control with a camera ``sensor`` hook.
* :mod:`control.repeats` -- statistics of position control over many runs (seeds, targets).
* :mod:`control.fusion` -- Kalman fusion of delayed vision and the pressure-model estimate.
* :mod:`control.sensors`, :mod:`control.logfile` -- pressure sensor model; logs with their provenance.
* :mod:`control.identify` -- least-squares Kv_HP / Kv_LP (and the initial state) from a log, 95 % intervals.
* :mod:`control.batch` -- Monte-Carlo over plant variants, serial or on a Dask cluster.
* :mod:`control.experiments` -- ``run_scenario(name, design=None, duration_s=None, **options)``.
* :mod:`control.warmup` -- ``warm_up()``: compile every kernel once per process.
* :mod:`control.cli` -- ``hea control simulate|identify|batch``.
"""
