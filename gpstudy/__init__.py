"""gpstudy: the studies of the reproduction, built on the maths of :mod:`gpcore`.

Orchestration that is not the paper's mathematics: datasets of many scenes and
rotations sharing one point set, the batched learner and its lattice search,
the SH sample-count study, and the result-file plumbing of the workflow's
scripts. Imports :mod:`gpcore`, never :mod:`gpreport`.

- :mod:`gpstudy.evaluator`  datasets on one point set; all objectives from one factorisation per point
- :mod:`gpstudy.search`     many bounded pattern searches sharing one memo, on a nested lattice
- :mod:`gpstudy.polish`     local models of a search's stencil: the model start and the polish
- :mod:`gpstudy.learning`   the learner of Section 5.1 (MLE eq 25 and RMSE), its records and grids
- :mod:`gpstudy.sh_study`   GP versus IPI and least squares (Section 5.3), sample-count search
- :mod:`gpstudy.io`         atomic result files, script logging, provenance
"""
