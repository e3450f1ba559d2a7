"""Rig stage: skeletons from spheres or MagicToon's template, bone-heat weights, posing by dragging joints."""
