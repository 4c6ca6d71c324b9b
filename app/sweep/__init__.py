"""Sweeps (``legstudio sweep``): many randomised scenarios planned and MuJoCo-checked, on
this machine's worker processes or on a Ray cluster (docs/sweeps.md).

* :mod:`app.sweep.spec` — the sweep document ``legstudio.sweep/1`` and its cases;
* :mod:`app.sweep.families` — the terrain families (terrains/builders.py, seeded);
* :mod:`app.sweep.engine` — one case's work, the local engine, the output folder;
* :mod:`app.sweep.ray_engine` — the same cases on Ray;
* :mod:`app.sweep.report` — ``report.html`` (self-contained).
"""
