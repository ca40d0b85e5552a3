"""The application: the ``hea`` command line, the main job (pipeline and its stages), the
vision-in-the-loop sensor and the report pages. It is the only package that combines several domain
packages (:mod:`elastomers`, :mod:`actuator_design`, :mod:`bench`, :mod:`control`, :mod:`vision`), which
stand on the foundation :mod:`hea_core`.
"""

__version__ = "0.1.0"
