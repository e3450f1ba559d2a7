"""The Rig tab: :mod:`~creator_nb.widgets.rig.panel` (template joints or spheres, then Rig),
:mod:`~creator_nb.widgets.rig.template` (placing the nine template joints) and
:mod:`~creator_nb.widgets.rig.sphere_linker` (CREATOR's sphere chains). The rigged models in the
3-D view belong to the view: :mod:`creator_nb.widgets.view.rig_view` (skinned meshes, joints to drag)
and its :mod:`~creator_nb.widgets.view.pose_bar`."""
