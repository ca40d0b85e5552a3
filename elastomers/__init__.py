"""Elastomers: the material library, Shore A -> modulus conversions, hyperelastic models and their fits.

Modules
-------
library      the materials table (``data/elastomers.csv``): the paper's PUR, TPE, NR, PDMS and cited others
hardness     Shore A -> Young's modulus (Gent 1958, log-linear, BS 903 / ISO 48) with validity ranges
hyperelastic incompressible strain-energy models (neo-Hookean, Mooney-Rivlin, Yeoh, Ogden, Gent,
             Arruda-Boyce) and ``fit``
stability    Drucker stability check of a model over a stretch range
fitting      joint least-squares fits over load cases (``fitting.fit``), standard errors, metrics
readers      tensile-test readers (tidy CSV, the Soft Robotics Materials Database semicolon files)
report       the material comparison page and its reusable pieces (``shore_table``, ``add_srmd_section``)
cli          ``hea materials list|modulus|fit|plot|report``
"""
