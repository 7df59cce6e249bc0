"""Reports: a study's results as one self-contained HTML page and its markdown.

``build_report("results/tts_doe")`` writes ``results/tts_doe/report/index.html``
and ``report.md`` (figures in ``report/figures/``): the study and its
provenance, the base scenario in the paper's terms (Figs 7–11, fatigue chain),
the design of experiments, the surrogates (LOO parity, Q², coverage,
response-surface maps with the design-life contour, S–N curve) and the Sobol'
indices with the ranking of the parameters. Parts that cannot be shown say why.
The command line is ``vtts report``.
"""

from studies.report.build import Report, build_report

__all__ = ["Report", "build_report"]
