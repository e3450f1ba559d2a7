"""ANIMA stage: labelled handles, ARAP deformation of their frames, lasso selection, prompt to animation."""
