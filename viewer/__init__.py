"""The viewer: reads fuzzygk MCAP recordings, never re-runs the planner.

* :mod:`fuzzygk.viewer.replay` (``fuzzygk replay``): an MCAP recording back into Rerun, through
  the same :class:`fuzzygk.recorders.rerun_recorder.RerunRecorder` a live plan uses.
* :mod:`fuzzygk.viewer.analysis` (``fuzzygk analyze``): rule-firing statistics, membership
  distributions, fallbacks and kinematic margins with Polars (lazy, over many runs;
  the implementation is :mod:`fuzzygk.viewer.stats`, loaded on first use).
* :mod:`fuzzygk.viewer.report` (``fuzzygk report``): PNG figures (:mod:`fuzzygk.viewer.figures`)
and a
  self-contained HTML page.

The command line of each (``add_arguments(parser)``, ``run(args)``) is in :mod:`fuzzygk.cli`,
above the viewer; heavy libraries (rerun, matplotlib) are imported inside functions.
"""
