"""The digital hydraulic drive's physical components, one a module, each with its equation (paper, Fig. 1b).

    tank --pump--> supply node (accumulator + line) --HP valve--> actuator --LP valve--> tank

* :mod:`~control.components.orifice` -- the valves' orifice flow, the paper's eq. (1); ``kv_from_orifice``.
* :mod:`~control.components.valve` -- the on/off valve armature: delay, movement and sticking times.
* :mod:`~control.components.pump` -- diaphragm pump and its DC motor's speed lag.
* :mod:`~control.components.pressure_switch` -- the supply's pressure switch with its hysteresis band.
* :mod:`~control.components.accumulator` -- the supply node: polytropic accumulator plus line compliance.
* :mod:`~control.components.actuator` -- the tube's port: ``p_A = C_A V_A`` or the design's p(V), its node.
* :mod:`~control.components.tank` -- the vented reservoir.

Each law is a small compiled function (numba, cached in its own module; none calls a compiled function of
another module), tested on its own against a hand-worked case. :mod:`control.plant.loop` assembles them into the
fixed-step loop.
"""
