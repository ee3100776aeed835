"""isph: incompressible SPH for rigid bodies in viscous fluid (Tofighi et al., J. Comput. Phys. 297, 2015)."""

__version__ = "0.1.0"
