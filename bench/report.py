"""Material comparison report from the bench store: the paper's Fig. 2-4 and Table II, fits, conclusions.

``comparison(store) -> Comparison`` computes the numbers (tables, fits, conclusions) that the page and the
app show; ``write_materials_report(db_path, out_dir) -> Path`` writes ``out_dir/materials.html`` (self-contained,
:class:`hea_core.html.Page`), the tables as ``shore_table.csv``, ``fits.csv``, ``analysis.csv``, the computed
conclusions as ``conclusions.json`` (``{"conclusions": [...]}``) and each figure as PNG and SVG beside it:

- ``fig2_force_pressure``: loading force vs pressure per elastomer at the paper's 240 turns, repeat
  mean with +-1 standard deviation error bars, and the fitted model (paper Fig. 2);
- ``fig3_bending_top``: bending angle at the top pressure per elastomer (paper Fig. 3);
- ``fig4_turns``: PDMS force and bending at the top pressure vs fiber turns (paper Fig. 4);
- ``residuals``: residuals of every model fit vs pressure.

Tables: Shore A hardness with the modulus estimates of ``elastomers.report.shore_table`` and the fitted
moduli (paper Table II), per-test analysis (hysteresis, noise floor, saturation), and the real SRMD
tensile fits section of ``elastomers.report.add_srmd_section``. Every conclusion sentence is computed
from the store's numbers; when the data do not decide a point, the sentence says so.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from elastomers.report import add_srmd_section, shore_table
from hea_core import paper
from hea_core.errors import InputError

PAPER_ORDER = ("PUR", "TPE", "NR", "PDMS")
PAPER_TURNS = paper.CHOSEN_TURNS


def _ordered(materials):
    known = [m for m in PAPER_ORDER if m in materials]
    return known + sorted(m for m in materials if m not in PAPER_ORDER)


def _load_stats(stats, test_id):
    st = stats[test_id]
    return st[st["direction"] == "load"].sort_values("step")


def _top(stats, tests, kind):
    """Per test of ``kind``: loading mean and std at its top step, and whether that is the declared top."""
    rows = []
    for rec in tests[tests["kind"] == kind].to_dict(orient="records"):
        L = _load_stats(stats, rec["test_id"])
        if L.empty:
            continue
        t = L.iloc[-1]
        rows.append(
            {
                "test_id": rec["test_id"],
                "material": rec["material"],
                "fiber_turns": int(rec["fiber_turns"]),
                "top_Pa": float(t["nominal_Pa"]),
                "declared_top_Pa": float(rec["step_stop_Pa"]),
                "mean": float(t["mean"]),
                "std": float(t["std"]) if np.isfinite(t["std"]) else 0.0,
                "n": int(t["n"]),
            }
        )
    return pd.DataFrame(rows)


@dataclass
class Comparison:
    """The numbers behind the material comparison (the report's page and the app show these).

    ``stats``: ``{test_id: bench.analysis.repeat_stats frame}``; ``force_top`` / ``bend_top``: per test its
    loading mean and std at its top step (``top_Pa``, ``declared_top_Pa``, ``mean``, ``std``, ``n``, SI);
    ``fits``: :class:`bench.fit.GroupFit` per (material, turns, kind) and ``fit_table`` their rows;
    ``analysis``: :func:`bench.analysis.test_table`; ``shore_table``: Shore A, modulus estimates and fitted
    moduli (paper Table II); ``conclusions``: the sentences computed from these numbers.
    """

    tests: pd.DataFrame
    actuator_tests: pd.DataFrame
    fits: list
    fit_table: pd.DataFrame
    analysis: pd.DataFrame
    stats: dict
    force_top: pd.DataFrame
    bend_top: pd.DataFrame
    shore_table: pd.DataFrame
    conclusions: list = field(default_factory=list)


def comparison(store) -> Comparison:
    """Compute the material comparison of an open :class:`bench.store.Store` (fits are cached in it).

    Raises
    ------
    hea_core.errors.InputError
        The store holds no force or bending tests.
    """
    from bench.analysis import test_table
    from bench.fit import fit_groups

    tests = store.tests()
    act = tests[tests["kind"].isin(["force", "bending"])]
    if act.empty:
        raise InputError("the store holds no force or bending tests to compare", file=store.path)
    fits = fit_groups(store)
    fit_df = pd.DataFrame([g.row() for g in fits])
    analysis, stats = test_table(store, with_stats=True)
    force_top = _top(stats, act, "force")
    bend_top = _top(stats, act, "bending")
    return Comparison(
        tests,
        act,
        fits,
        fit_df,
        analysis,
        stats,
        force_top,
        bend_top,
        _shore_fit_table(act, fit_df),
        _conclusions(force_top, bend_top, fit_df, analysis),
    )


def write_materials_report(db_path, out_dir, *, generator: str = "hea report materials", progress=None) -> Path:
    """Write the material comparison page and its figures; returns the HTML path.

    ``generator`` (the command that wrote it) and the store are recorded in the page's ``hea:`` meta
    entries (:func:`hea_core.html.read_meta`), so a later command can tell whose page it would replace.
    ``progress`` (a bar with ``update()``) advances once per real tensile curve fitted, most of the time.

    Nothing is created when it fails: not the store (a report never makes one), not ``out_dir``.

    Raises
    ------
    hea_core.errors.InputError
        The database does not exist, is not a bench store (an empty file, another SQLite database) or
        holds no actuator tests.
    """
    db_path = Path(db_path)
    if not db_path.is_file():
        raise InputError("bench database not found (run `hea bench ingest` first)", file=db_path)
    out = Path(out_dir)
    # the output folders this call would create: removed again if it fails
    new_dirs = [d for d in (out, *out.parents) if not d.exists()]
    try:
        return _write_materials_report(db_path, out, generator, progress)
    except BaseException:
        for d in new_dirs:  # deepest first; a folder someone else filled meanwhile is left alone
            if d == out:
                shutil.rmtree(d, ignore_errors=True)
            else:
                try:
                    d.rmdir()
                except OSError:
                    break
        raise


def _write_materials_report(db_path: Path, out: Path, generator: str, progress) -> Path:
    import warnings

    from bench.store import Store
    from hea_core.html import Page

    # create=False: a report reads a store, never makes one; it opens the file read-write without creating
    # it (gone since the check above: InputError), and refuses an empty file or another SQLite database
    # instead of writing the store's schema into it
    with Store(db_path, create=False) as store, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = comparison(store)  # refuses a store without actuator tests before any file is written
        out.mkdir(parents=True, exist_ok=True)
        tests, act, fits, fit_df = c.tests, c.actuator_tests, c.fits, c.fit_table
        analysis, stats, force_top, bend_top = c.analysis, c.stats, c.force_top, c.bend_top
        page = Page(
            "Elastomer comparison: force, bending, fiber turns and moduli",
            meta={"page": "materials", "generator": generator, "source": f"bench store {db_path}"},
        )
        n_syn = int(act["synthetic"].sum())
        if n_syn:
            gens = ", ".join(
                sorted(
                    {
                        f"{g} (seed {int(s)})"
                        for g, s in act.loc[act["synthetic"], ["generator", "seed"]].itertuples(index=False)
                        if g is not None and s is not None and s == s
                    }
                )
            )
            page.p(
                f"SYNTHETIC DATA: {n_syn} of {len(act)} actuator tests in this store are synthetic, made by "
                f"{gens or 'a generator'} from the project's own models; they show what the pipeline does, "
                "not what the paper's actuators did.",
                cls="synthetic",
            )
        page.p(
            f"Store: {db_path} ({len(act)} actuator tests, {int((tests['kind'] == 'tensile').sum())} tensile "
            "tests). Pressures in kPa (the paper's '0.5 to 5 KPa' read as 0.5-5 bar, see data/bench/README.md "
            "and actuator_design). Error bars: +-1 standard deviation over repeats of the plateau means."
        )
        conclusions = c.conclusions
        page.h("Conclusions (computed from the store)")
        page.raw("<ul>" + "".join(f"<li>{_esc(c)}</li>" for c in conclusions) + "</ul>")

        page.h("Force vs pressure (paper Fig. 2)")
        fig2 = _fig_force(stats, act, fits, out)
        if fig2:
            page.image_file(
                fig2,
                f"Loading force vs pressure at {PAPER_TURNS} turns, mean +- 1 std over repeats; "
                "dashed: the model at the fitted modulus.",
            )
        else:
            page.p(f"No force tests at {PAPER_TURNS} turns in the store.", cls="note")
        page.h("Bending at the top pressure (paper Fig. 3)")
        fig3 = _fig_bending(bend_top, out)
        if fig3:
            page.image_file(
                fig3, f"Bending angle at the top pressure, {PAPER_TURNS} turns, mean +- 1 std over repeats."
            )
        else:
            page.p(f"No bending tests at {PAPER_TURNS} turns in the store.", cls="note")
        page.h("Effect of fiber turns on PDMS (paper Fig. 4)")
        fig4 = _fig_turns(force_top, bend_top, out)
        if fig4:
            page.image_file(
                fig4,
                "PDMS force and bending at the top pressure vs fiber turns; open markers: the test "
                "stopped below the declared top pressure (value at its own top step, the pressure written under it).",
            )
        else:
            page.p("Fewer than two PDMS turn counts in the store.", cls="note")

        page.h("Shore A hardness, modulus estimates and fitted moduli (paper Table II)")
        shore = c.shore_table
        _write_csv(shore, out / "shore_table.csv")
        _write_csv(fit_df, out / "fits.csv")
        _write_csv(analysis, out / "analysis.csv")
        _write_json({"conclusions": conclusions, "db": str(db_path)}, out / "conclusions.json")
        page.table(
            shore,
            caption="mu in MPa. Estimates: elastomers.hardness "
            "(Gent 1958, log-linear, BS 903); fitted: bench.fit on the loading branch, 95 % interval.",
        )
        page.h("All model fits")
        shown = fit_df.copy()
        for c in ("mu_Pa", "mu_ci_low_Pa", "mu_ci_high_Pa", "shore_mu_Pa", "true_mu_Pa"):
            shown[c] = shown[c].astype(float) / 1e6
        shown = shown.rename(columns=lambda c: c.replace("_Pa", "_MPa"))
        page.table(
            shown,
            caption="One fit per material, turns and test kind. true_mu: the value a synthetic "
            "file was generated with (empty for real data).",
        )
        res = _fig_residuals(fits, out)
        if res:
            page.image_file(res, "Residuals (data - model) of each fit vs pressure.")
        page.h("Per-test analysis")
        page.table(
            _analysis_table(analysis),
            caption="Top-step loading mean +- std; hysteresis loop area "
            "(integral of unloading - loading over pressure) and largest gap; noise floor (pooled "
            "within-plateau std); saturation pressure (lowest step from which the loading curve stays "
            "within max(5 % of its rise, 2 median std)).",
        )
        page.h("Methods and limits")
        page.p(
            "Models: actuator_design's free-bending moment balance and blocked tip force (Polygerinos et al. "
            "2015, adapted to the circular tube) with a neo-Hookean wall; force tests use the contact angle "
            "in their metadata (the tube's angle where its tip meets the load cell). One shear modulus is "
            "fitted per material, turns and test kind to the loading plateaus (the unloading branch carries "
            "the loss an elastic model lacks); the 95 % interval is repeat-clustered, so with three repeats "
            "it is wide. A force test held straight (contact angle 0) cannot identify a modulus: the model's "
            "force p Q / L does not depend on it, and the fit says so."
        )
        page.p(
            "Ingest rejects any sample off the declared step pattern, so a continuous LabVIEW log with ramps "
            "between plateaus must be trimmed to its plateaus first; direction and repeat not logged are "
            "inferred from the step sequence, assuming equal dwell on each plateau."
        )
        _srmd(page, store, tests, progress)
        html = page.write(out / "materials.html")
    return html


def _write_csv(df: pd.DataFrame, path: Path) -> None:
    from hea_core.atomic import write_table

    write_table(df, path)


def _write_json(obj, path: Path) -> None:
    from hea_core.atomic import write_text
    from hea_core.output import dumps

    write_text(path, dumps(obj) + "\n")


def _esc(s):
    import html

    return html.escape(s)


def _fig_force(stats, act, fits, out):
    from hea_core import plotting

    f = act[(act["kind"] == "force") & (act["fiber_turns"] == PAPER_TURNS)]
    if f.empty:
        return None
    fig, ax = plotting.new_figure(size=(6.4, 4.2))
    fitmap = {(g.material, g.kind): g for g in fits if g.fiber_turns == PAPER_TURNS}
    for mat in _ordered(f["material"].unique()):
        for tid in f[f["material"] == mat]["test_id"]:
            L = _load_stats(stats, tid)
            line = ax.errorbar(
                L["nominal_Pa"] / 1e3, L["mean"], yerr=L["std"].fillna(0.0), marker="o", ms=3, capsize=3, label=f"{mat}"
            )
        g = fitmap.get((mat, "force"))
        if g is not None and g.mu_Pa is not None:
            o = np.argsort(g.pressure_Pa)
            ax.plot(g.pressure_Pa[o] / 1e3, g.predicted[o], "--", color=line[0].get_color(), lw=1)
    ax.set_xlabel("pressure (kPa)")
    ax.set_ylabel("tip force (N)")
    ax.set_title(f"Force output, {PAPER_TURNS} turns")
    ax.legend()
    return _save(fig, out, "fig2_force_pressure")


def _save(fig, out, name):
    from hea_core import plotting
    from hea_core.atomic import atomic_path

    with atomic_path(out / f"{name}.svg") as tmp:
        fig.savefig(tmp, format="svg", bbox_inches="tight")
    plotting.save(fig, out / f"{name}.png")
    return out / f"{name}.png"


def _fig_bending(bend_top, out):
    from hea_core import plotting

    b = bend_top[bend_top["fiber_turns"] == PAPER_TURNS] if len(bend_top) else bend_top
    if b.empty:
        return None
    b = b.set_index("material").loc[_ordered(b["material"].unique())].reset_index()
    fig, ax = plotting.new_figure(size=(5.5, 3.8))
    ax.bar(b["material"], np.degrees(b["mean"]), yerr=np.degrees(b["std"]), capsize=4, color="#4878a8")
    tops = sorted(set(b["top_Pa"] / 1e3))
    ax.set_ylabel("bending angle (deg)")
    ax.set_title(f"Bending at {', '.join(f'{t:g}' for t in tops)} kPa, {PAPER_TURNS} turns")
    return _save(fig, out, "fig3_bending_top")


def _fig_turns(force_top, bend_top, out):
    """Force and bending of the PDMS tubes vs turns, one panel each (on twin axes the two curves sat on
    each other and hid the markers); a test that stopped before its declared top pressure is an open marker
    with the pressure it reached written under it, centred, so labels of neighbours do not overlap."""
    from hea_core import plotting

    def pdms(df):
        return df[df["material"] == "PDMS"].sort_values("fiber_turns") if len(df) else df

    f, b = pdms(force_top), pdms(bend_top)
    if len(f) < 2 and len(b) < 2:
        return None
    fig, axes = plotting.new_figure(nrows=2, size=(6.4, 5.2), sharex=True)
    stopped_any = False
    for df, axis, color, label, scale in (
        (f, axes[0], "#c44e52", "force (N)", 1.0),
        (b, axes[1], "#4878a8", "bending (deg)", 180 / math.pi),
    ):
        axis.set_ylabel(label, color=color)
        if df.empty:
            axis.text(0.5, 0.5, "no test", transform=axis.transAxes, ha="center", va="center")
            continue
        full = np.isclose(df["top_Pa"], df["declared_top_Pa"]).astype(bool)
        axis.plot(df["fiber_turns"], df["mean"] * scale, "-", color=color, lw=1, alpha=0.6, zorder=1)
        d1, d0 = df[full], df[~full]
        if len(d1):
            axis.errorbar(
                d1["fiber_turns"],
                d1["mean"] * scale,
                yerr=d1["std"] * scale,
                color=color,
                fmt="o",
                capsize=3,
                zorder=3,
                label="at the declared top pressure",
            )
        if len(d0):
            stopped_any = True
            axis.plot(
                d0["fiber_turns"],
                d0["mean"] * scale,
                "o",
                mfc="white",
                mew=1.5,
                color=color,
                ms=7,
                zorder=3,
                label="stopped earlier (pressure reached below)",
            )
            for _, r in d0.iterrows():
                axis.annotate(
                    f"{r['top_Pa'] / 1e3:g} kPa",
                    (r["fiber_turns"], r["mean"] * scale),
                    textcoords="offset points",
                    xytext=(0, -14),
                    ha="center",
                    fontsize=7,
                    color=color,
                )
        lo, hi = float((df["mean"] * scale).min()), float((df["mean"] * scale).max())
        pad = 0.12 * (hi - lo if hi > lo else abs(hi) or 1.0)
        axis.set_ylim(lo - 2 * pad, hi + pad)  # room under the lowest marker for its label
        axis.legend(loc="lower right", fontsize=7)
    axes[1].set_xlabel("fiber turns over the length")
    axes[0].set_title("PDMS: effect of fiber turns at the top pressure" + (" each test reached" if stopped_any else ""))
    return _save(fig, out, "fig4_turns")


def _fig_residuals(fits, out):
    from hea_core import plotting

    fs = [g for g in fits if g.mu_Pa is not None]
    if not fs:
        return None
    fig, axes = plotting.new_figure(1, 2, size=(9.0, 3.6))
    for ax, kind, unit, scale in ((axes[0], "force", "N", 1.0), (axes[1], "bending", "deg", 180 / math.pi)):
        for g in fs:
            if g.kind == kind:
                ax.plot(
                    g.pressure_Pa / 1e3,
                    (g.observed - g.predicted) * scale,
                    ".",
                    ms=4,
                    label=f"{g.material} {g.fiber_turns}",
                )
        ax.axhline(0, color="k", lw=0.8)
        ax.set_xlabel("pressure (kPa)")
        ax.set_ylabel(f"residual ({unit})")
        ax.set_title(f"{kind} fits")
        ax.legend(fontsize=6, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.16))  # below: no point hidden
    return _save(fig, out, "residuals")


def _shore_fit_table(act, fit_df):

    mats = [m for m in _ordered(act["material"].unique())]
    try:
        tab = shore_table(materials=[m for m in mats if m in PAPER_ORDER] or PAPER_ORDER)
    except InputError:
        tab = pd.DataFrame({"material": mats})
    keep = [c for c in tab.columns if c == "material" or c == "shore_a" or c.startswith("mu_")]
    tab = tab[keep].copy()
    for kind in ("bending", "force"):
        sub = fit_df[(fit_df["kind"] == kind) & (fit_df["fiber_turns"] == PAPER_TURNS)].set_index("material")
        col = []
        for m in tab["material"]:
            if m in sub.index and sub.loc[m, "mu_Pa"] == sub.loc[m, "mu_Pa"] and sub.loc[m, "mu_Pa"] is not None:
                r = sub.loc[m]
                col.append(f"{r['mu_Pa'] / 1e6:.3g} [{r['mu_ci_low_Pa'] / 1e6:.3g}, {r['mu_ci_high_Pa'] / 1e6:.3g}]")
            else:
                col.append("not identifiable" if m in sub.index else "no test")
        tab[f"fitted_mu_{kind}_MPa"] = col
    return tab


def _analysis_table(a: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for r in a.to_dict(orient="records"):
        is_f = r["value_column"] == "force_N"
        sc, unit = (1.0, "N") if is_f else (180 / math.pi, "deg")

        def fmt(v, s=sc):
            return "" if v is None or v != v else f"{v * s:.3g}"

        rows.append(
            {
                "test_id": r["test_id"],
                "kind": r["kind"],
                "material": r["material"],
                "turns": r["fiber_turns"],
                "unit": unit,
                "top_kPa": "" if r["top_pressure_Pa"] is None else f"{r['top_pressure_Pa'] / 1e3:g}",
                "top_mean": fmt(r["top_mean"]),
                "top_std": fmt(r["top_std"]),
                "loop_area_unit_kPa": fmt(
                    None if r["hysteresis_loop_area"] is None else r["hysteresis_loop_area"] / 1e3
                ),
                "max_gap": fmt(r["hysteresis_max_gap"]),
                "noise_floor": fmt(r["noise_floor"]),
                "saturation_kPa": "none"
                if r["saturation_pressure_Pa"] is None
                else f"{r['saturation_pressure_Pa'] / 1e3:g}",
            }
        )
    return pd.DataFrame(rows)


def _conclusions(force_top, bend_top, fit_df, analysis) -> list[str]:
    """Sentences computed from the data; nothing here is a hard-coded finding."""
    out = []

    def at240(df):
        return df[df["fiber_turns"] == PAPER_TURNS] if len(df) else df

    f, b = at240(force_top), at240(bend_top)
    if len(f) >= 2:
        f = f.sort_values("mean", ascending=False)
        hi, lo = f.iloc[0], f.iloc[-1]
        sep = hi["mean"] - f.iloc[1]["mean"]
        noise = math.hypot(hi["std"], f.iloc[1]["std"])
        out.append(
            f"Highest force at the top pressure ({hi['top_Pa'] / 1e3:g} kPa, {PAPER_TURNS} turns): "
            f"{hi['material']}, {hi['mean']:.3g} +- {hi['std']:.2g} N; lowest: {lo['material']}, "
            f"{lo['mean']:.3g} N"
            + ("" if sep > 2 * noise else f" (the lead over {f.iloc[1]['material']} is within the repeat scatter)")
            + ". The paper reports TPE highest and PUR poorest: "
            + (
                "the same order at both ends."
                if hi["material"] == "TPE" and lo["material"] == "PUR"
                else "these data order them differently."
            )
        )
    if len(b) >= 2:
        b = b.sort_values("mean", ascending=False)
        hi = b.iloc[0]
        near90 = [r["material"] for _, r in b.iterrows() if abs(math.degrees(r["mean"]) - 90) <= 20]
        out.append(
            f"Largest bending at the top pressure: {hi['material']}, {math.degrees(hi['mean']):.3g} deg "
            f"(then "
            + ", ".join(f"{r['material']} {math.degrees(r['mean']):.3g}" for _, r in b.iloc[1:].iterrows())
            + " deg). Within 20 deg of the paper's 'about 90 deg': "
            + (", ".join(near90) if near90 else "none")
            + "."
        )
    if len(analysis):
        sat = analysis[(analysis["kind"] == "force") & analysis["saturation_pressure_Pa"].notna()]
        if len(sat):
            out.append(
                "Force saturates (loading curve flat within tolerance up to the top step) in: "
                + "; ".join(
                    f"{r['material']} {r['fiber_turns']} turns from {r['saturation_pressure_Pa'] / 1e3:g} kPa"
                    for _, r in sat.iterrows()
                )
                + ". The paper: PDMS force constant above 2."
            )
        else:
            out.append(
                "No force test saturates: every loading curve still rises at its top steps (the paper "
                "saw PDMS force constant above 2; the models used for these data have no such limit)."
            )
    for kind, df, unit in (("force", force_top, "N"), ("bending", bend_top, "deg")):
        p = df[(df["material"] == "PDMS") & np.isclose(df["top_Pa"], df["declared_top_Pa"])] if len(df) else df
        if len(p) >= 2:
            best = p.sort_values("mean", ascending=False).iloc[0]
            v = best["mean"] * (1 if kind == "force" else 180 / math.pi)
            out.append(
                f"PDMS {kind} at the top pressure is largest at {best['fiber_turns']} turns ({v:.3g} {unit}) "
                f"among {sorted(int(t) for t in p['fiber_turns'])} turns reaching it; the paper found "
                f"240 turns best: " + ("consistent." if best["fiber_turns"] == 240 else "not reproduced.")
            )
    ok = fit_df[fit_df["mu_Pa"].notna() & fit_df["shore_mu_Pa"].notna()] if len(fit_df) else fit_df
    if len(ok):
        r = ok["fit_over_shore"]
        out.append(
            f"Fitted shear moduli are {r.min():.2f} to {r.max():.2f} times the Shore-A (Gent) estimates "
            f"over {len(ok)} fits; {int(fit_df['mu_Pa'].isna().sum())} group(s) did not identify a modulus."
        )
        tr = ok[ok["true_mu_Pa"].notna()]
        if len(tr):
            r = tr["mu_Pa"] / tr["true_mu_Pa"]
            parts = []
            for kind in ("bending", "force"):
                k = r[tr["kind"] == kind]
                if len(k):
                    parts.append(
                        f"{kind} {k.min():.2f}-{k.max():.2f} (median |deviation| {100 * (k - 1).abs().median():.1f} %)"
                    )
            out.append(
                "On synthetic files the fitted moduli are these multiples of the generating ones: "
                + "; ".join(parts)
                + ". The reference set is made by the FEM (actuator_design.fem) and fitted with the reduced model, "
                "so this is the reduced model's form error seen through the fit, not noise: theta ~ p/mu, so an "
                "angle error e moves the bending modulus by about e; the force at a contact angle departs more, "
                "as the FEM's load cell is a point stop on a tube free to take an S shape and the reduced "
                "model's is a constant-curvature arc."
            )
    return out


def _srmd(page, store, tests, progress=None):
    t = tests[tests["kind"] == "tensile"]
    if t.empty:
        return

    dirs = sorted({str(Path(s).parent) for s in t["source"]})
    materials = [Path(s).stem for s in t["source"] if Path(s).parent == Path(dirs[0])]
    add_srmd_section(page, dirs[0], materials=materials, progress=progress)
