"""Actuator design: the fiber-reinforced elastomer tube (geometry, bending mechanics, blocked force,
p(V) compliance, kinematics, payload elastica), its trimesh meshes, design sweeps and the chosen design.

Modules (one concept each):

- :mod:`~actuator_design.geometry` ``Design`` (SI fields, validation, masses, Shore-A default model), ``Segment``
- :mod:`~actuator_design.section` quadrature over the wall section about the strain-limiting layer
- :mod:`~actuator_design.wall` the axial law of the wall held at its outer radius by the turns
- :mod:`~actuator_design.turns` what the hoop turns do: ballooning between turns, (optional) skin stiffening
- :mod:`~actuator_design.calibration` the FEM correction factors of the reduced model
- :mod:`~actuator_design.bending` free bending by moment balance: ``bending_angle``, ``curvature``, ``solve``
- :mod:`~actuator_design.force` ``blocked_force(design, p, angle_rad)``
- :mod:`~actuator_design.volume` p(V) and the compliance C_A
- :mod:`~actuator_design.extension` free extension of a segment without the axial fiber
- :mod:`~actuator_design.junction` the end zone of a fiber end beside an extending segment (FEM correction)
- :mod:`~actuator_design.evaluate` any design's responses (segments in series): ``evaluate``
- :mod:`~actuator_design.kinematics` ``tip_from_angle``, ``angle_from_tip`` (``UnreachableTip``), bore volume
- :mod:`~actuator_design.elastica` shape under payload and self-weight, payload limits
- :mod:`~actuator_design.meshes` watertight meshes, bent shapes, the casting mould, export
- :mod:`~actuator_design.sweep` sweeps through serial / process / Dask executors, Pareto front, rules
- :mod:`~actuator_design.designfile` ``design.json`` (schema ``hea-design/2``) writer and loader
- :mod:`~actuator_design.validation` the reduced model's agreement with the FEM reference points
  (the project's own reference model, not measurements)
- :mod:`~actuator_design.report` the pressure-unit question, the turns effect, C_A, agreement with the FEM
- :mod:`~actuator_design.fem` the nonlinear FEM reference (felupe), its verification and sweeps

Findings (model output; numbers and sources in ``data/design/README.md``):

- The bore pressure carried through the held wall doubles the bending drive (p pi r_o^3 against the cap's
  p Q); the Polygerinos-type balance without it bends the paper's tube half as much as the FEM.
- The paper's "0.5 to 5 KPa" is 0.5 to 5 bar: at 5 kPa every tube bends under 3 deg and pushes 47 mN.
- C_A of PDMS/240 at 200 kPa: 5.0e10 Pa/m^3 (FEM); the paper's 3.3e11 needs mu = 2.6 MPa, 5.2 x Shore A.
- 240 turns is not the optimum: bending and force rise to ~60 turns (ballooning between sparse turns) and
  are flat within 0.2 % from 60 to 240 turns.
"""
