"""critera: certified planning of the free rotation φ of a hexapod machine tool."""

__version__ = "0.1.0"
