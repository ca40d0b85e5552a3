"""hea_core.numbacache: a kernel cached with its dependencies' stamp sees an edit to a dependency.

Each step runs in a fresh interpreter (numba reads its cache at the first call in a process), with its own
NUMBA_CACHE_DIR. The control case, a plain ``cache=True`` kernel calling the same leaf, shows the stale
cache the rule guards against: so the test would notice if the stamp stopped doing its job.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from hea_core import numbacache

LEAF = "from numba import njit\n\nSTEP = {step}\n\n\n@njit(cache=True)\ndef leaf(x):\n    return x + STEP\n"
USER = textwrap.dedent(
    """
    from numba import njit

    from hea_core.numbacache import dependency_cache
    from stamppkg.leaf import STEP, leaf

    CACHE = dependency_cache(__name__, ("stamppkg",))


    @njit(cache=CACHE)
    def stamped(x):
        return leaf(x) * 10 + STEP
    """
)
# the same kernel in a module that is not registered: numba's own stamp (this file only)
PLAIN = textwrap.dedent(
    """
    from numba import njit

    from stamppkg.leaf import STEP, leaf


    @njit(cache=True)
    def plain(x):
        return leaf(x) * 10 + STEP
    """
)
RUN = textwrap.dedent(
    """
    import json
    from stamppkg import plain, user
    out = {"stamped": user.stamped(1), "plain": plain.plain(1), "cache": user.CACHE}
    out["stamped_hits"] = sum(user.stamped.stats.cache_hits.values())
    out["plain_hits"] = sum(plain.plain.stats.cache_hits.values())
    print(json.dumps(out))
    """
)


def _run(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(tmp_path)}
    env.pop("NUMBA_CACHE_LOCATOR_CLASSES", None)
    r = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_an_edit_to_a_dependency_recompiles_the_stamped_kernel_and_only_it(tmp_path):
    pkg = tmp_path / "stamppkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "user.py").write_text(USER)
    (pkg / "plain.py").write_text(PLAIN)
    (pkg / "leaf.py").write_text(LEAF.format(step=1))
    first = _run(tmp_path)
    assert first["cache"] is True
    assert (first["stamped"], first["plain"]) == (21, 21)
    again = _run(tmp_path)
    assert again["stamped_hits"] == 1 and again["plain_hits"] == 1  # both loaded from the disk cache
    # the leaf changes (same size, new content: the stamp hashes content, not only time stamps)
    (pkg / "leaf.py").write_text(LEAF.format(step=2))
    edited = _run(tmp_path)
    assert edited["stamped"] == 32 and edited["stamped_hits"] == 0  # recompiled with the new leaf
    assert edited["plain"] == 21 and edited["plain_hits"] == 1  # numba's own stamp: the stale cache


def test_the_stamp_covers_every_source_file_of_the_packages(tmp_path, monkeypatch):
    pkg = tmp_path / "stamppkg2"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "deep.py").write_text("A = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    s0 = numbacache.packages_stamp(("stamppkg2",))
    assert numbacache.packages_stamp(("stamppkg2",)) == s0
    (pkg / "sub" / "deep.py").write_text("A = 2\n")
    assert numbacache.packages_stamp(("stamppkg2",)) != s0
    (pkg / "sub" / "new.py").write_text("")
    assert len({s0, numbacache.packages_stamp(("stamppkg2",))}) == 2


def test_a_misspelt_package_is_an_error_at_import():
    with pytest.raises(ImportError, match="contrl"):
        numbacache.dependency_cache("x", ("contrl",))


def test_controls_assembled_kernels_are_cached_with_the_stamp():
    from control.controllers import position_kernel
    from control.identify import replay
    from control.laws import model_based
    from control.plant import loop

    for mod in (loop, replay, position_kernel, model_based):
        assert mod.CACHE is True, mod.__name__
        assert numbacache._DEPENDENCIES[mod.__name__] == ("control", "hea_core")


def test_the_stamped_modules_import_project_code_only_from_their_stamped_packages():
    """One level suffices: what those imports reach is cached kernels that follow the plain rule."""
    import ast
    import importlib

    for name, packages in numbacache._DEPENDENCIES.items():
        if name.startswith("stamppkg"):
            continue
        tree = ast.parse(importlib.util.find_spec(name).origin and open(importlib.util.find_spec(name).origin).read())
        for node in ast.walk(tree):
            mods = []
            if isinstance(node, ast.ImportFrom) and not node.level:
                mods = [node.module or ""]
            elif isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            for m in mods:
                top = m.split(".")[0]
                if top in ("hea_core", "elastomers", "actuator_design", "bench", "control", "vision", "hea"):
                    assert top in packages, f"{name} imports {m}, outside its cache stamp {packages}"
        importlib.import_module(name)


def test_hea_defaults_the_numba_cache_to_the_checkout_or_the_user_cache(tmp_path):
    from hea_core.numbacache import default_cache_dir, set_default_cache_dir

    checkout = tmp_path / "checkout"
    checkout.mkdir()
    (checkout / "pyproject.toml").write_text("")
    (checkout / "Makefile").write_text("")
    assert default_cache_dir(checkout, environ={}) == checkout / ".numba-cache"
    wheel = tmp_path / "site-packages"
    wheel.mkdir()
    env = {"XDG_CACHE_HOME": str(tmp_path / "xdg")}
    assert default_cache_dir(wheel, environ=env) == tmp_path / "xdg" / "hea-toolkit" / "numba"
    # a value already set (make, CI, the user) is kept
    env = {"NUMBA_CACHE_DIR": "/somewhere"}
    assert set_default_cache_dir(env) == "/somewhere"
    env = {}
    assert set_default_cache_dir(env) == env["NUMBA_CACHE_DIR"] != ""


def test_hea_run_from_a_shell_uses_the_checkout_cache(tmp_path):
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    code = (
        "import os, hea.cli\ntry:\n    hea.cli.main(['--version'])\nexcept SystemExit:\n    pass\n"
        "print(os.environ['NUMBA_CACHE_DIR'])"
    )
    r = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    root = Path(__file__).resolve().parents[2]
    assert Path(r.stdout.split()[-1]) == root / ".numba-cache"
