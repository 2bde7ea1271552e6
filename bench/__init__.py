"""touchbench: compare touch-based controllers for physical human-robot interaction on scripted pushes."""

__version__ = "0.1.0"
