"""The 3-D view and its tools.

- :mod:`~creator_nb.widgets.view.viewport`: the scene's models in three.js, orbit / edit modes;
- :mod:`~creator_nb.widgets.view.drag`: dragging handles with Pickers on an invisible plane;
- :mod:`~creator_nb.widgets.view.pointer`: the pointer's DOM events (ends of drags, hover highlights);
- :mod:`~creator_nb.widgets.view.gizmo`: a translate gizmo (axis and plane constrained drags);
- :mod:`~creator_nb.widgets.view.lasso`: selecting vertices with a lasso drawn over the view;
- :mod:`~creator_nb.widgets.view.rig_view`: rigged models as skinned meshes with joints to drag, and
  :mod:`~creator_nb.widgets.view.pose_bar`, their display and pose controls.

The geometry of pointing (rays, drag planes, hits, lasso selections) is :mod:`creator_nb.pipelines.pick`;
the three.js pieces they share are :mod:`creator_nb.widgets.three`.
"""
