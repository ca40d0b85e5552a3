"""The pipeline's stages: thin glue over the five packages (see :mod:`hea.pipeline`), and their dependency graph.

Each stage is one module with a ``run(ctx)`` function that reads what it needs from the config and from
earlier stages' files in ``ctx.out``, writes its own files to ``ctx.out/<name>/``, its headline figures to
``ctx.summary[name]`` and its report section (:class:`hea.context.Section`), and a ``DEPENDS_ON`` tuple: the
stages whose files it reads.
"""

from hea.config import STAGES
from hea.stages import bench, control, design, loop, materials

#: stage name -> module, in pipeline order
STAGE_MODULES = {"bench": bench, "materials": materials, "design": design, "control": control, "loop": loop}

#: The pipeline's dependency graph: what each stage reads from the stages before it (each stage module's
#: ``DEPENDS_ON``; the report, which only assembles the folder, reads every stage). A stage run alone
#: (``--stages``) reuses those stages' files in the output folder. When a stage runs, every stage that
#: depends on it (directly or not) and is not run with it is marked stale in summary.json and in the page
#: until it is run again; the report is rebuilt after every run.
DEPENDS_ON: dict[str, tuple[str, ...]] = {
    **{name: mod.DEPENDS_ON for name, mod in STAGE_MODULES.items()},
    "report": tuple(STAGE_MODULES),
}


def dependants(stage: str) -> tuple[str, ...]:
    """The stages that read, directly or through others, what ``stage`` writes (pipeline order)."""
    found: set[str] = set()
    frontier = [stage]
    while frontier:
        s = frontier.pop()
        for other, deps in DEPENDS_ON.items():
            if s in deps and other not in found:
                found.add(other)
                frontier.append(other)
    return tuple(s for s in STAGES if s in found)
