"""Batch conversion of photos of drawings: the runner behind ``creator-nb convert``.

>>> from creator_nb.batch import find_inputs, options_from, run_batch    # doctest: +SKIP
>>> jobs = find_inputs("drawings/", "out/")                               # doctest: +SKIP
>>> run_batch(jobs, options_from("glb,gif", motion="jump"), "out/", workers=2)   # doctest: +SKIP

:mod:`~creator_nb.batch.inputs` (folders, globs, CSV lists; output names and collisions),
:mod:`~creator_nb.batch.job` (one input: options, its key, the outputs),
:mod:`~creator_nb.batch.runner` (serial or Dask, retries, the summary),
:mod:`~creator_nb.batch.joints` (the template's joints from the silhouette).
"""
from __future__ import annotations

from creator_nb.batch.inputs import find_inputs
from creator_nb.batch.job import FORMATS, MOTIONS, Job, Options, options_from, run_job
from creator_nb.batch.runner import Summary, connect, local_cluster, run_batch

__all__ = ["find_inputs", "options_from", "run_batch", "run_job", "local_cluster", "connect", "Job", "Options",
           "Summary", "FORMATS", "MOTIONS"]
