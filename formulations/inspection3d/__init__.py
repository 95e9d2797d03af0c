"""3D multi-goal inspection planning with covering spaces (thesis A5)."""
