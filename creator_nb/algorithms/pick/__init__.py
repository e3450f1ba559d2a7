"""Picking: ray hits, constrained drags along axes and planes, lasso selection on the screen."""
