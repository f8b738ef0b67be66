"""Pictures (PNG) of regions, grasps, ropes, trajectories and validation results.

One module per subject; all use the non-interactive Agg backend and the helpers
of :mod:`cagesim.plots.common`. Importing :mod:`analytic` never imports this.
"""
