"""Rig stage: the human template, sphere meshes, bone-heat weights, forward kinematics and skinning."""
