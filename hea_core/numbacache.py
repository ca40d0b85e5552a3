"""numba's on-disk cache for kernels that assemble compiled code of other modules.

numba keys a cached kernel (``cache=True``) on a hash of the file that defines it. A kernel that calls or
inlines compiled functions of other modules, or reads their constants, freezes that code into its cache
entry, and a change to those other files alone would go unseen: the cache would silently run old code.
That is why CONTRIBUTING's numba rule forbids ``cache=True`` on such kernels.

:func:`dependency_cache` lifts the rule for one module with a stated set of packages: it registers, in
front of numba's own cache locators, a locator whose source stamp is numba's stamp of the defining file
*and* a SHA-256 over every ``.py`` file of the named packages (relative path and content). Any edit to any
of those files changes the stamp; numba then finds the index stale, recompiles and overwrites it. Cache
files stay where numba puts them (``NUMBA_CACHE_DIR`` or ``__pycache__``).

Use, at the top of the module, before its kernels are decorated (numba picks the locator when the
decorator runs)::

    CACHE = dependency_cache(__name__, ("control", "hea_core"))

    @njit(cache=CACHE)
    def loop(...): ...

It returns False (compile in memory, no cache: always correct) when numba's locator hook is not there or
``NUMBA_CACHE_LOCATOR_CLASSES`` overrides the locators. The hook is numba's ``CacheImpl._locator_classes``
list (``_CacheImpl`` before numba 0.6x); a test checks that an edit to a dependency is seen.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
from pathlib import Path

#: module name -> packages whose sources stamp its kernels' cache
_DEPENDENCIES: dict[str, tuple[str, ...]] = {}


def _package_files(package: str) -> tuple[Path, list[Path]]:
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise ImportError(f"dependency_cache: {package!r} is not an installed package")
    base = Path(list(spec.submodule_search_locations)[0])
    return base, sorted(base.rglob("*.py"))


@functools.cache
def _file_digest(path: str, mtime_ns: int, size: int) -> bytes:
    # keyed on (mtime, size) like numba's own stamp, so a file edited while the process runs is re-hashed
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).digest()


def packages_stamp(packages: tuple[str, ...]) -> str:
    """SHA-256 (hex) over the relative path and content of every ``.py`` file of ``packages``."""
    h = hashlib.sha256()
    for pkg in packages:
        base, files = _package_files(pkg)
        for f in files:
            st = os.stat(f)
            h.update(f"{pkg}/{f.relative_to(base).as_posix()}\0".encode())
            h.update(_file_digest(str(f), st.st_mtime_ns, st.st_size))
    return h.hexdigest()


def _locator_class():
    """The locator class, built on numba's (None when numba has no such hook)."""
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - numba is a dependency
        return None
    base = getattr(caching, "_CacheLocator", None)
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    if base is None or impl is None or not isinstance(getattr(impl, "_locator_classes", None), list):
        return None

    class DependencyStampedLocator(base):
        """numba's locator for the function, with the dependency packages' hash added to its stamp."""

        def __init__(self, inner, packages):
            self._inner = inner
            self._packages = packages

        def ensure_cache_path(self):
            return self._inner.ensure_cache_path()

        def get_cache_path(self):
            return self._inner.get_cache_path()

        def get_disambiguator(self):
            return self._inner.get_disambiguator()

        def get_source_stamp(self):
            return (self._inner.get_source_stamp(), packages_stamp(self._packages))

        @classmethod
        def from_function(cls, py_func, py_file):
            packages = _DEPENDENCIES.get(getattr(py_func, "__module__", None))
            if packages is None:
                return None
            for other in impl._locator_classes:
                if other is cls:
                    continue
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner, packages)
            return None

    return DependencyStampedLocator, impl


@functools.lru_cache(maxsize=1)
def _install():
    """Put the locator first in numba's list, once; returns it, or None when not possible."""
    found = _locator_class()
    if found is None:
        return None
    cls, impl = found
    if cls not in impl._locator_classes:
        impl._locator_classes.insert(0, cls)
    return cls


def dependency_cache(module_name: str, packages: tuple[str, ...]) -> bool:
    """Register ``module_name``'s kernels for a cache stamped by ``packages``; the value for ``cache=``.

    Parameters
    ----------
    module_name : str
        ``__name__`` of the module whose kernels are cached.
    packages : tuple of str
        Every package whose compiled code or constants the kernels may use (the module's own included).

    Returns
    -------
    bool
        True when the cache is safe to enable; False when it must stay off (compile in memory).
    """
    from numba.core import config

    packages = tuple(packages)
    for pkg in packages:
        _package_files(pkg)  # fail at import on a misspelt package, not at the first compile
    if getattr(config, "CACHE_LOCATOR_CLASSES", None) or _install() is None:
        return False
    _DEPENDENCIES[module_name] = packages
    return True


#: environment variable numba reads, once, when it is first imported
CACHE_ENV = "NUMBA_CACHE_DIR"


def default_cache_dir(package_root: Path | None = None, environ=None) -> Path:
    """Where ``hea`` keeps numba's compiled kernels when ``NUMBA_CACHE_DIR`` is not set.

    A checkout (the packages installed editable from a folder with ``pyproject.toml`` and ``Makefile``)
    uses ``.numba-cache/`` in that folder: the same cache ``make demo``, ``make test`` and the tests use,
    so a kernel compiled by any of them is loaded by ``hea`` run from a shell, and ``make clean`` removes
    it. Any other install (a wheel in site-packages, whose folder may not be writable and is shared by
    unrelated programs) uses the user's cache folder, ``$XDG_CACHE_HOME/hea-toolkit/numba`` (default
    ``~/.cache/hea-toolkit/numba``). Without a cache folder numba writes into ``__pycache__`` beside the
    sources when it can and otherwise recompiles every run (24-43 s for some commands).
    """
    env = os.environ if environ is None else environ
    root = Path(__file__).resolve().parent.parent if package_root is None else Path(package_root)
    if (root / "pyproject.toml").is_file() and (root / "Makefile").is_file() and os.access(root, os.W_OK):
        return root / ".numba-cache"
    base = env.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "hea-toolkit" / "numba"


def set_default_cache_dir(environ=None) -> str:
    """Set ``NUMBA_CACHE_DIR`` to :func:`default_cache_dir` unless it is set; returns the value in force.

    Must run before numba is first imported (numba reads the variable once, at import).
    """
    env = os.environ if environ is None else environ
    if not env.get(CACHE_ENV):
        env[CACHE_ENV] = str(default_cache_dir(environ=env))
    return env[CACHE_ENV]
