"""Facts declared once: the frame rate, tolerances and limits shared across the package."""
