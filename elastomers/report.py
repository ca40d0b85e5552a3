"""The material comparison page and its reusable pieces (the bench report uses them too).

- :func:`shore_table` -- the paper's Shore A table with each conversion's modulus.
- :func:`plot_fit` -- data and fitted curves per load case.
- :func:`add_srmd_section` -- fits of real SRMD tensile curves, added to a :class:`hea_core.html.Page`.
- :func:`write_materials_page` -- the library page (``hea report materials`` without ``--db``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from elastomers import hardness
from elastomers.library import PAPER_MATERIALS, get_material, load_materials

DEFAULT_SRMD = ("Dragon Skin 30", "Dragon Skin 20", "Dragon Skin 10 MEDIUM", "Ecoflex 00-30", "Ecoflex 00-50")


def shore_table(method: str = "all", materials=PAPER_MATERIALS):
    """The paper's Shore A table with the modulus of each conversion.

    Parameters
    ----------
    method : str
        ``"all"`` or one of :data:`elastomers.hardness.METHODS`.
    materials : sequence of str
        Library names (default the paper's four, in its order).

    Returns
    -------
    pandas.DataFrame
        ``material, shore_a`` then per method ``E_<method>_MPa, mu_<method>_MPa, <method>_in_range``.
    """
    import pandas as pd

    methods = hardness.METHODS if method == "all" else (method,)
    rows = []
    for name in materials:
        m = get_material(name)
        row = {"material": m.name, "shore_a": m.shore_a}
        for meth in methods:
            e = hardness.shore_a_to_modulus(m.shore_a, meth, warn=False)
            row[f"E_{meth}_MPa"] = e.E_Pa / 1e6
            row[f"mu_{meth}_MPa"] = e.mu_Pa / 1e6
            row[f"{meth}_in_range"] = "yes" if e.in_range else "no (extrapolated)"
        rows.append(row)
    return pd.DataFrame(rows)


def _shore_figure():
    from hea_core import plotting

    fig, ax = plotting.new_figure(size=(6.4, 4.0))
    s = np.linspace(5, 95, 400)
    for meth, style in zip(hardness.METHODS, ("-", "--", ":")):
        E = np.array([hardness.shore_a_to_modulus(v, meth, warn=False).E_Pa for v in s]) / 1e6
        lo, hi = hardness.VALID_RANGES[meth]
        inr = (s >= lo) & (s <= hi)
        (line,) = ax.semilogy(s[inr], E[inr], style, lw=2, label=f"{meth} (valid {lo:g}-{hi:g})")
        ax.semilogy(s, np.where(inr, np.nan, E), style, lw=0.8, color=line.get_color(), alpha=0.6)
    for name in PAPER_MATERIALS:
        m = get_material(name)
        ax.axvline(m.shore_a, color="0.6", lw=0.6)
        ax.text(m.shore_a, 0.12, name, rotation=90, va="bottom", ha="right", fontsize=8)
    ax.set_xlabel("Shore A hardness")
    ax.set_ylabel("Young's modulus E (MPa)")
    ax.set_ylim(0.1, 100)
    plotting.plain_log_ticks(ax)
    ax.legend(loc="upper left")
    ax.set_title("Shore A -> E (thin lines: outside the method's range)")
    return fig


def plot_fit(data, result, out=None, title: str | None = None):
    """Data and the fitted model's nominal stress per load case.

    Parameters
    ----------
    data : path or DataFrame
        What was fitted (read with :func:`elastomers.readers.as_tidy`).
    result : elastomers.fitting.FitResult
    out : path, optional
        Where to save (PNG/SVG); without it the figure is returned open.
    """
    from elastomers.readers import as_tidy
    from hea_core import plotting

    df = as_tidy(data)
    fig, ax = plotting.new_figure(size=(6.0, 4.0))
    for mode in result.modes:
        d = df[df["mode"] == mode]
        lam = d["stretch"].to_numpy(float)
        (pts,) = ax.plot(
            lam, d["nominal_stress_Pa"].to_numpy(float) / 1e6, "o", ms=3, mfc="none", alpha=0.45, label=f"{mode} data"
        )
        grid = np.linspace(min(1.0, lam.min()), lam.max(), 300)
        ax.plot(
            grid,
            result.model.nominal_stress(grid, mode) / 1e6,
            "-",
            lw=1.6,
            color=pts.get_color(),
            label=f"{mode} {result.model.name}",
            zorder=3,
        )
    ax.set_xlabel("stretch")
    ax.set_ylabel("nominal stress (MPa)")
    ax.legend()
    ax.set_title(title or f"{result.model.name} fit ({result.residual} residual)")
    if out is None:
        return fig
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    plotting.save(fig, out)
    return out


def _fit_table(results: dict):
    import pandas as pd

    rows = []
    for name, r in results.items():
        row = {"material": name, "points": r.n_points, "mu0_kPa": r.model.mu0 / 1e3}
        for k, v in r.params.items():
            se = r.std_errors.get(k)
            row[k] = f"{v:.4g}" + (f" ± {se:.2g}" if se is not None else "")
        m = r.metrics["uniaxial"]
        row["R2"] = m["r2"]
        row["mean_rel_error_pct"] = 100 * m["mean_rel_error"]
        row["stable"] = "yes" if r.stable else "no"
        rows.append(row)
    return pd.DataFrame(rows)


def add_srmd_section(
    page, srmd_dir, materials=DEFAULT_SRMD, model: str = "yeoh", terms: int = 3, level: int = 2, progress=None
) -> list:
    """Fit real SRMD uniaxial curves and add figures and a parameter table to ``page``.

    Parameters
    ----------
    page : hea_core.html.Page
    srmd_dir : path
        Folder of SRMD files (``<material>.csv``).
    materials : sequence of str
        Material names as the files are named.
    model, terms : str, int
        Model fitted to each (default three-term Yeoh).
    progress : object with ``update()``, optional
        A progress bar advanced once per material (:mod:`hea_core.progress`).

    Returns
    -------
    list of elastomers.fitting.FitResult
        One per material found, in order; a missing file is noted on the page and skipped.
    """
    from elastomers.fitting import fit
    from elastomers.readers import read_srmd_file, srmd_path
    from hea_core import plotting
    from hea_core.errors import InputError

    page.h(f"Real tensile curves: {model} fits (Soft Robotics Materials Database)", level)
    page.p(
        "Uniaxial pull-to-failure tests (ASTM D412 die C, Instron 5569, crosshead strain) from Marechal "
        "et al., Soft Robotics 8(3), 2021, doi:10.1089/soro.2019.0115, ODbL. Engineering strain and "
        "stress as published; stretch = 1 + strain; each curve is cut after its highest stress "
        "(rupture). Relative residuals, floor 1 % of the largest stress."
    )
    results, fitted = [], {}
    for name in materials:
        try:
            path = srmd_path(srmd_dir, name)
        except InputError as exc:
            page.p(f"{name}: not found ({exc.message})", cls="note")
            continue
        df = read_srmd_file(path)
        r = fit(df, model=model, terms=terms)
        results.append(r)
        fitted[name] = r
        fig = plot_fit(df, r, title=f"{name}: {model}" + (f"-{terms}" if model in ("yeoh", "ogden") else ""))
        page.figure(
            fig,
            caption=f"{name} ({df.attrs.get('supplier') or 'supplier n/a'}): {len(df)} points "
            f"to stretch {df['stretch'].max():.2f}, {df.attrs['rows_dropped_after_failure']} "
            f"post-failure row(s) dropped. {r.stability.summary()}.",
        )
        plotting.close(fig)
        for w in r.warnings:
            page.p(f"{name}: {w}", cls="note")
        if progress is not None:
            progress.update()
    if fitted:
        page.table(_fit_table(fitted), caption=f"{model} parameters (Pa) with standard errors from the Jacobian")
    return results


def hardness_check_table(results):
    """Shore A conversions against the initial shear modulus fitted to real curves.

    For each fit whose material is in the library with a Shore A hardness: the fitted ``mu0`` and, per
    method, ``mu = E/3`` from the hardness and its ratio to the fitted value. Returns a DataFrame (empty
    when no fitted material has a Shore A value).
    """
    import pandas as pd

    from hea_core.errors import InputError

    rows = []
    for r in results:
        try:
            mat = get_material(r.material or "")
        except InputError:
            continue
        if mat.shore_a is None:
            continue
        row = {"material": mat.name, "shore_a": mat.shore_a, "fitted_mu0_kPa": r.model.mu0 / 1e3}
        for meth in hardness.METHODS:
            e = hardness.shore_a_to_modulus(mat.shore_a, meth, warn=False)
            row[f"mu_{meth}_kPa"] = e.mu_Pa / 1e3
            row[f"{meth}_over_fit"] = e.mu_Pa / r.model.mu0
            row[f"{meth}_in_range"] = "yes" if e.in_range else "no"
        rows.append(row)
    return pd.DataFrame(rows)


def write_materials_page(out_dir, srmd_dir=None, *, generator: str = "hea report materials") -> Path:
    """Write ``out_dir/materials.html``: library, Shore A conversions, SRMD fits. Returns its path.

    ``srmd_dir`` defaults to ``hea_core.paths.shared_dir()/data/soft-robotics-materials-database``; when that
    does not exist the page says so instead of the fits. ``generator`` is recorded in the page's ``hea:``
    meta entries (:func:`hea_core.html.read_meta`).
    """
    from hea_core import plotting
    from hea_core.html import Page
    from hea_core.paths import shared_dir

    out_dir = Path(out_dir)
    if srmd_dir is None:
        s = shared_dir()
        cand = None if s is None else s / "data" / "soft-robotics-materials-database"
        srmd_dir = cand if cand is not None and cand.is_dir() else None
    page = Page(
        "Elastomers for the hydraulic actuator: hardness, modulus and hyperelastic fits",
        meta={
            "page": "materials",
            "generator": generator,
            "source": f"library and tensile files {Path(srmd_dir)}" if srmd_dir else "library",
        },
    )
    page.p(
        "The paper (Kelageri et al., Appendix) compares four tube elastomers by Shore A hardness only. "
        "This page converts those hardnesses to moduli with three published correlations, each with "
        "its range of validity, and fits hyperelastic models to real tensile curves of soft-robotics "
        "silicones, since the paper's own materials have no published stress-strain data."
    )
    page.h("The paper's elastomers: Shore A -> modulus")
    page.table(
        shore_table("all"),
        caption="E and mu = E/3 (MPa) by Gent 1958, Kunz & Studer 2006 "
        "(log-linear) and BS 903 / ISO 48; 'no' marks an extrapolation outside the method's range",
    )
    fig = _shore_figure()
    page.figure(fig, caption="The three conversions; thick where each source supports it")
    plotting.close(fig)
    page.p(
        "The conversions disagree by up to about a factor of two at the paper's hardnesses (PUR: "
        "10 to 23 MPa), and PDMS (37) "
        "lies below Gent's range: a modulus from hardness is an estimate to within tens of percent, "
        "not a measurement.",
        cls="note",
    )
    lib = load_materials()[
        ["name", "family", "shore_a", "hardness", "hardness_scale", "supplier", "density_kg_per_m3", "source"]
    ]
    # an empty Shore A means "measured on another scale", which the hardness columns show; not a NaN
    lib["shore_a"] = [("-" if v != v else f"{v:g}") for v in lib["shore_a"]]
    page.h("Materials library")
    page.table(lib, caption="data/elastomers.csv (densities with their sources in the file)")
    if srmd_dir is None:
        page.p(
            "The real SRMD tensile files (../shared/data/soft-robotics-materials-database) were not found "
            "on this machine, so no fits of measured curves are shown.",
            cls="note",
        )
    else:
        results = add_srmd_section(page, srmd_dir)
        check = hardness_check_table(results)
        if not check.empty:
            page.h("How far does hardness go? Conversions against fitted moduli")
            page.table(
                check,
                caption="mu from Shore A (supplier's hardness) against the initial shear modulus "
                "mu0 of the fit to the real curve; ratios > 1 mean the conversion is stiffer",
            )
            page.p(
                "The Dragon Skin hardnesses (10-30 Shore A) lie below or at the edge of every "
                "conversion's range. The SRMD strains come from the crosshead (the specimen outside the "
                "gauge length stretches too: Dragon Skin 30 breaks here at 709 % strain, against 364 % "
                "elongation at break in Smooth-On's bulletin), so the fitted moduli are low estimates.",
                cls="note",
            )
    return page.write(out_dir / "materials.html")
