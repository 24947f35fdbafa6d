"""The studies of ``rrvctl reproduce``, one module per study.

Each module defines ``KEY``, a plain result dataclass, ``compute(context) -> result`` (the
numerics, no figure), ``render(result, context) -> StudyResult`` (tables, figures, text) and
``STUDY``; :class:`rrvctl.reproduce.Study` says how to add one, and
:data:`rrvctl.reproduce.registry.STUDIES` lists them in report order. The private modules
``_*.py`` hold helpers shared by several studies. A study module imports only what it uses:
importing it alone does not import the others, and matplotlib is imported only inside the
renderers, through :mod:`rrvctl.plots`.
"""
