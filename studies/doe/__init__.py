"""Design of experiments: study files, samplers, samples, running and storing them.

=====================  ==========================================================
``definition``         :class:`StudyDefinition`, :class:`Parameter`, :class:`StudyError`
``study_file``         study files: parse, validate, :func:`points_study` (a
                       ``points`` study built in code)
``analysis_settings``  the ``[analysis]`` table of a study file (what ``learn``
                       and the report do with the results)
``points``             the ``[[points]]`` table of the ``points`` sampler
``samplers``           unit-hypercube designs (LHS blocks, Sobol', factorial)
``samples``            the design as validated scenarios with their seeds
``evaluate``           one sample through the model (the joblib task)
``runner``             :func:`run_study`: plan, run in parallel, resume
``worker_start``       the workers started (and warmed) while the parent plans
``fork_server``        opt-in: workers forked from one warm server (``vtts`` does)
``worker_preload``     what that server imports and loads before forking
``store``              the results folder: records, samples and per-clip tables, lock
``schema``             what a stored record and the design must hold (checked on read)
``quarantine``         bad sample files set aside in ``samples/quarantine/``
``status``             counts of a results folder (``vtts study status``)
``progress``           the progress bar
``version``            the code version stamped on every sample
=====================  ==========================================================

The public names are re-exported by :mod:`studies`.
"""
