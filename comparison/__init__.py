"""The paper's Table 2 comparison, apart from the planner core (``fuzzygk`` never imports it).

* :mod:`fuzzygk.comparison.registry`: every planner compared, by name (``PLANNERS``): how to run
  it, whether it is seeded, what it honours by construction, what it needs installed.
* :mod:`fuzzygk.comparison.harness`: run planners on scenarios, turn every path into the robot's
  steps and measure and check them alike (:func:`~fuzzygk.comparison.harness.compare`, one row
  per run).
* :mod:`fuzzygk.comparison.optimum`: the footprint-aware optimum (A*, string-pulled).
* :mod:`fuzzygk.comparison.tables`: Table 2 from the rows; markdown.
* :mod:`fuzzygk.comparison.movingai`: scenarios from MovingAI ``.map``/``.scen`` files.
* :mod:`fuzzygk.comparison.peers`: the optional geometric peers (OMPL; scipy's csgraph Dijkstra).
* :mod:`fuzzygk.comparison.kinodynamic`: OMPL's Dubins and control planners (optional).
* :mod:`fuzzygk.cli.bench`: ``fuzzygk bench``.
"""
