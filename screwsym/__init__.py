"""screwsym: closed-form principal twists of multi-DOF manipulators with dual numbers."""

__version__ = "0.1.0"
