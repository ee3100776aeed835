"""The error a step raises when the run cannot go on (non-finite values, particles leaving the domain, a solve that
does not converge, a body that runs away or overlaps another)."""


class SimulationUnstable(RuntimeError):
    pass
