"""What the 2-D and 3-D step solvers share: the named stages in their order, and the bookkeeping over them (the
restart state as the union of the stages' ``STATE``, what they rebuild from the set-up, ``SETUP``, the linear
solvers and their statistics). ``advance`` is each dimension's own, running the stages in the order of
``STAGES``."""

from __future__ import annotations

import math

import numpy as np


class StageSequence:
    """The stages of one step, as attributes named by ``STAGES``, with the restart owners of ``STATE_OWNERS``."""

    STAGES = ("roles", "fields", "positions", "viscous", "projection", "rigid", "contact")
    # the particles, the bodies and the neighbour list are restart state as a whole
    STATE_OWNERS = ("particles", "bodies", "nl")

    def stage_arrays(self, kind: str) -> dict[str, object]:
        """Each array name of ``kind`` ('STATE' or 'SETUP') with the stage that holds it."""
        owners = {}
        for name in self.STAGES:
            stage = getattr(self, name)
            for array in getattr(stage, kind):
                if array in owners:
                    raise ValueError(f"two stages declare {kind} array {array!r}")
                owners[array] = stage
        return owners

    def restart_state(self) -> dict[str, np.ndarray]:
        """The arrays of a restart, named ``owner.attribute``: ``solver.NAME`` for a stage's declared state
        (``solver.p_previous``), and every array of the particles, the bodies and the neighbour list."""
        out = {f"solver.{name}": getattr(stage, name) for name, stage in self.stage_arrays("STATE").items()}
        for owner_name in self.STATE_OWNERS:
            owner = getattr(self, owner_name)
            items = vars(owner).items() if not hasattr(owner, "__dataclass_fields__") else (
                (f, getattr(owner, f)) for f in owner.__dataclass_fields__)
            out.update({f"{owner_name}.{k}": v for k, v in items if isinstance(v, np.ndarray)})
        return out

    def use_settings(self, settings) -> None:
        """Every stage steps with ``settings`` from now on (a test compares two predictors from one state)."""
        self.settings = settings
        for name in self.STAGES:
            stage = getattr(self, name)
            if hasattr(stage, "settings"):
                stage.settings = settings

    def linear_solvers(self) -> dict[str, object]:
        """The linear solvers the config uses, by name: a restart keeps their state."""
        built = {"pressure": self.projection.solver, "viscous": self.viscous.solver,
                 "coupled": self.viscous.coupled_solver}
        return {name: solver for name, solver in built.items() if solver is not None}

    def statistics(self) -> dict[str, float]:
        """The last step's solver statistics (a restart keeps them for the first sample after it)."""
        return {"pressure_iterations": int(self.projection.iterations),
                "pressure_residual": float(self.projection.residual),
                "viscous_iterations": int(self.viscous.iterations)}

    def restore_statistics(self, values: dict) -> None:
        self.projection.iterations = int(values.get("pressure_iterations", 0))
        self.projection.residual = float(values.get("pressure_residual", 0.0))
        self.viscous.iterations = int(values.get("viscous_iterations", 0))

    def time_step(self) -> float:
        """Δt = ξ min(h/|u|_max, ρ_min h² Re/μ_max, √(h/|g|)) (Eq. 18), with the stages' own limits (the repulsion's
        near contact, the explicit viscous one); the viscous limit is dropped in implicit mode (where nothing else
        limits the step, the fluid's own viscous limit with μ_f stands in). ``max_speed`` is the dimension's."""
        s, F = self.settings, self.fields
        limits = []
        umax = self.max_speed()
        if umax > 0:
            limits.append(s.h / umax)
        if s.g_step > 0:
            limits.append(math.sqrt(s.h / s.g_step))
        for stage_limit in (self.contact.step_limit(), self.viscous.step_limit()):
            if stage_limit is not None:
                limits.append(stage_limit)
        if not limits:
            # nothing moves and nothing drives (a fluid at rest without body force): the implicit step is
            # limited by the fluid's own diffusion time, not by the body's penalty viscosity
            limits.append(float(F.rho.min()) * s.h * s.h * s.reynolds / s.mu_fluid)
        dt = s.cfl * min(limits)
        if s.dt_max is not None:
            dt = min(dt, s.dt_max)
        return dt
