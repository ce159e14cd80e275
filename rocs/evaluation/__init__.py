"""The paper's evaluation (section 4) as reproducible reports.

One module per experiment (stability, coverage, correlation, semantics, conceptual,
substitution), the paper's printed tables as data (:mod:`paper_tables`), and
:func:`~rocs.evaluation.report.write_report`, which puts them into one report.
"""
