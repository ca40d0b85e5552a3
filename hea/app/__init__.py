"""``hea app``: the interactive web application (Dash + Plotly) over the same store and models as the CLI.

Layout: :mod:`hea.app.services` maps every page action to library calls and returns what the CLI's
``--json`` returns for the same inputs (tested); :mod:`hea.app.jobs` runs long work in background threads
with progress; :mod:`hea.app.uploads` keeps uploads in a temporary folder under a size limit;
:mod:`hea.app.server` builds the Dash app and serves it; :mod:`hea.app.pages` holds one module a page
(Bench, Materials, Design, Drive, Vision) with its layout and callbacks, which only call their ``services/<page>.py``.
"""
