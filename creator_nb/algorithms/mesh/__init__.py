"""Triangle meshes: vertex normals, checks (holes, islands, non-manifold edges) and repairs."""
