"""Inverse design: from what the user needs (angles, tip poses, a tip path, force, volume, strength) to a tube,
found by a well-kept optimiser on the reduced model and checked by the FEM.

Modules (one concept each):

- :mod:`~actuator_design.inverse.targets` targets and limits, their normalised errors, the TOML and CSV readers
- :mod:`~actuator_design.inverse.materials` the materials to consider with their modulus uncertainty and strength
- :mod:`~actuator_design.inverse.space` design variables and fabrication limits
- :mod:`~actuator_design.inverse.strength` the strength margin against the elongation at break ("unknown" without)
- :mod:`~actuator_design.inverse.responses` one design scored against the targets (the reduced model)
- :mod:`~actuator_design.inverse.problem` the pymoo mixed-variable problem
- :mod:`~actuator_design.inverse.search` pymoo's mixed-variable GA / NSGA-II, then the scipy polish
- :mod:`~actuator_design.inverse.robustness` probabilities of meeting each target under the modulus uncertainty
- :mod:`~actuator_design.inverse.verify` the FEM check (Dask, cached), the model's error, output space mapping
- :mod:`~actuator_design.inverse.mapping` the output space mapping's aim and its Broyden-updated Jacobian
- :mod:`~actuator_design.inverse.answer` the whole run, the choice and the answer document

Entry point: :func:`actuator_design.inverse.answer.design_inverse`; the CLI is ``hea design inverse``.
"""
