"""The pipeline's stages: thin glue over the five packages (see :mod:`hea.pipeline`).

Each stage is one module with a ``run(ctx)`` function that reads what it needs from the config and from
earlier stages' files in ``ctx.out``, writes its own files to ``ctx.out/<name>/``, its headline figures to
``ctx.summary[name]`` and its report section (:class:`hea.context.Section`).
"""

from hea.stages import bench, control, design, loop, materials

#: stage name -> module, in pipeline order
STAGE_MODULES = {"bench": bench, "materials": materials, "design": design, "control": control, "loop": loop}
