"""wtmrc: model reference control of wind turbines with Takagi-Sugeno fuzzy systems.

An executable reproduction of Brunner, Fortmann and Schulte, "Model Reference
Control for Wind Turbine Systems in Full Load Region based on Takagi-Sugeno Fuzzy
Systems", on the NREL 5 MW reference turbine, and a library to design the same
kind of controller for other turbines.

Importing the package is cheap: heavy dependencies (cvxpy, matplotlib) are only
imported by the modules that need them.
"""

__version__ = "0.1.0"
