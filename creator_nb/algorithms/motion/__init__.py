"""Motion stage: keyframe interpolation (slerp, Catmull-Rom) and motion paths."""
