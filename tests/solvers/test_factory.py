"""The factories build the solvers a config uses and only those (isphcli/solvers/factory.py); the enum values
say what each solver is, and the earlier spelling of the pressure solver still loads."""

import pytest

from isphcli.cases.builders import build
from isphcli.config.identity import state_hash
from isphcli.config.models import Numerics, PressureSolver, ViscousPreconditioner
from isphcli.solvers.amg_cg import AmgCG
from isphcli.solvers.base import Scratch
from isphcli.solvers.coupled_cg import CoupledCG
from isphcli.solvers.diagonal_cg import DiagonalCG
from isphcli.solvers.factory import build_pressure_solver, build_viscous_solver
from isphcli.solvers.jacobi import Jacobi
from isphcli.solvers.stiff_block_cg import StiffBlockCG
from isphcli.step import StepSolver
from tests.validation.runner import load


@pytest.mark.parametrize("value,kind", [("amg_cg", AmgCG), ("jacobi", Jacobi), ("cg", AmgCG)])
def test_the_pressure_solver_is_the_one_named(value, kind):
    solver = build_pressure_solver(Numerics(pressure_solver=value), Scratch())
    assert type(solver) is kind and solver.singular


@pytest.mark.parametrize("value,kind", [("stiff_block", StiffBlockCG), ("diagonal", DiagonalCG), ("amg", AmgCG)])
def test_the_viscous_solver_is_the_one_named(value, kind):
    numerics = Numerics(viscous="implicit", viscous_form="laplacian", viscous_preconditioner=value)
    assert type(build_viscous_solver(numerics, Scratch(), coupled=False)) is kind


@pytest.mark.parametrize("viscous,form,coupled", [("explicit", "stress", False), ("explicit", "laplacian", False),
                                                  ("implicit", "laplacian", False), ("implicit", "stress", True),
                                                  ("implicit", "body_relative", True)])
def test_the_coupled_solver_is_built_only_where_the_components_are_coupled(viscous, form, coupled):
    numerics = Numerics(viscous=viscous, viscous_form=form)
    built = build_viscous_solver(numerics, Scratch(), coupled=True)
    assert (type(built) is CoupledCG) if coupled else built is None
    assert (build_viscous_solver(numerics, Scratch(), coupled=False) is None) == (viscous == "explicit")


def test_a_step_solver_holds_no_unused_solver():
    config = load("sdd", numerics__resolution=8, numerics__viscous="implicit", numerics__viscous_form="laplacian")
    solver = StepSolver(config, build(config))
    assert solver.viscous.coupled_solver is None and type(solver.viscous.solver) is StiffBlockCG
    explicit = load("sdd", numerics__resolution=8, numerics__viscous="explicit")
    solver = StepSolver(explicit, build(explicit))
    assert solver.viscous.coupled_solver is None and solver.viscous.solver is None


def test_the_earlier_spelling_is_read_as_the_new_value():
    """A config stored with ``pressure_solver: cg`` (run files, checkpoints, studies) is the config with amg_cg:
    the same run, the same state hash."""
    now = load("sdd", numerics__resolution=8)
    stored = now.model_dump(mode="json")
    assert stored["numerics"]["pressure_solver"] == "amg_cg"
    stored["numerics"]["pressure_solver"] = "cg"
    again = type(now).model_validate(stored)
    assert again.numerics.pressure_solver is PressureSolver.amg_cg
    assert state_hash(again) == state_hash(now)
    assert [v.value for v in PressureSolver] == ["amg_cg", "jacobi"]
    assert [v.value for v in ViscousPreconditioner] == ["stiff_block", "diagonal", "amg"]
