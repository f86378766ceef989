"""The accuracy and speed report (``lieverify report``).

``collect`` runs every chosen target through ``verify.runner.run`` with one budget and seed;
``findings`` classifies each failing cell of a target (wrong answer, non-principal, NaN,
crash, …) with its reproducer; ``record`` builds the JSON record (schema versioned, enough to
rerun); ``timing`` measures speed through the worker beside the exemplary implementation and a
plain memory copy; ``plots`` draws the figures (matplotlib, Agg); ``markdown`` and ``html``
render the pages; ``claims`` brings in the seed note's verdicts; ``build`` writes it all.
"""
