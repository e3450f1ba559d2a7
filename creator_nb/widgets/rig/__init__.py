"""The Rig tab: :mod:`~creator_nb.widgets.rig.panel` (template joints or spheres, then Rig),
:mod:`~creator_nb.widgets.rig.sphere_linker` (CREATOR's sphere chains), and the rigged models in the
3-D view, :mod:`~creator_nb.widgets.rig.view` (skinned meshes, joints to drag) with its
:mod:`~creator_nb.widgets.rig.pose_bar`."""
