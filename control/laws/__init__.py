"""The control laws, one a module; the runners (:mod:`control.plant.loop`,
:mod:`control.controllers.position`) only schedule them.

* :mod:`~control.laws.model_based` -- Section III-C: the model-based choice among the three valve
  combinations, with its tolerance, and the controller's own volume/pressure estimate (compiled).
* :mod:`~control.laws.switching` -- Section III-D, eq. (2): the sign law with a dead band.
* :mod:`~control.laws.pi` -- the PI position law with conditional-integration anti-windup.
* :mod:`~control.laws.kalman` -- the scalar Kalman update of the model's tip bias and its steady state.
"""
