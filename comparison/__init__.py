"""The paper's Table 2 comparison, apart from the planner core (``fuzzygk`` never imports it).

* :mod:`comparison.registry`: every planner compared, by name (``PLANNERS``): how to run
  it, whether it is seeded, what it honours by construction, what it needs installed.
* :mod:`comparison.harness`: run planners on scenarios, turn every path into the robot's
  steps and measure and check them alike (:func:`~comparison.harness.compare`, one row
  per run).
* :mod:`comparison.optimum`: the footprint-aware optimum (A*, string-pulled).
* :mod:`comparison.tables`: Table 2 from the rows; markdown.
* :mod:`comparison.movingai`: scenarios from MovingAI ``.map``/``.scen`` files.
* :mod:`comparison.peers`: the optional geometric peers (OMPL; scipy's csgraph Dijkstra).
* :mod:`comparison.kinodynamic`: OMPL's Dubins and control planners (optional).
* :mod:`comparison.cli`: ``fuzzygk bench``.
"""
