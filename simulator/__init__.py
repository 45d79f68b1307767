"""Executes plans in PyBullet (DIRECT mode) through per-platform process modules, records the motion
for meshcat, and converts URDF robot descriptions to SRDL. Pure Python: never imports Django."""
