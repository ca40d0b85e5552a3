"""The app's pages, one module a page: ``PATH``, ``TITLE``, ``layout(state)`` and ``register(app, state)``."""
