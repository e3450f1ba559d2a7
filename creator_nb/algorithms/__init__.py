"""Pure numpy algorithms, by stage: they import nothing of creator_nb but :mod:`creator_nb.errors`
and :mod:`creator_nb.constants` (and each other within ``algorithms``).

- :mod:`~creator_nb.algorithms.sketch`: strokes to a closed, inflated, smoothed mesh (CREATOR).
- :mod:`~creator_nb.algorithms.photo`: a photo of a paper drawing to regions (MagicToon).
- :mod:`~creator_nb.algorithms.mesh`: normals, checks and repairs of triangle meshes.
- :mod:`~creator_nb.algorithms.rig`: skeletons, sphere meshes, bone heat, skinning.
- :mod:`~creator_nb.algorithms.motion`: keyframe interpolation and motion paths.
- :mod:`~creator_nb.algorithms.deform`: as-rigid-as-possible deformation (ANIMA).
- :mod:`~creator_nb.algorithms.pick`: rays, drag constraints and lasso selection.
- :mod:`~creator_nb.algorithms.camera`: pinhole cameras, planes, sheets of paper, occluders.
"""
