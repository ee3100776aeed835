"""The linear solvers of the step, one module each, behind the one interface of ``base`` (``base.LinearSolver``);
``factory`` builds the ones a config uses."""
