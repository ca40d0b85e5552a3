"""Identification of the valve flow factors from a logged pressure response.

* :mod:`control.identify.replay` -- the compiled model: logged commands through the plant's components.
* :mod:`control.identify.kv` -- ``identify_kv``: least-squares Kv_HP, Kv_LP and the initial pressure, 95 %
  intervals.
* :mod:`control.identify.from_log` -- ``identify_log``: from a log file and its provenance.
"""
