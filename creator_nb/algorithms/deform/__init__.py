"""Deform stage: as-rigid-as-possible deformation and the closest rotations it needs."""
