"""Running the paper's bench: the device protocol, a device emulator, the host runtime and its experiments.

``rig`` sits above ``control`` and ``vision`` (it runs their laws, plant and renderer) and below the
application ``hea``. One module, :mod:`rig.drive`, imports control's names, so a move inside control is a
one-file change here.
"""
