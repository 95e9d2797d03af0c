"""Geometry for the planning models: polygon maps, visibility, shortest paths among obstacles,
window intervals along paths."""
