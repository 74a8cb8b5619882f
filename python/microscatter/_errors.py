"""Warning categories raised by the compiled module."""


class FitWarning(UserWarning):
    """A warning of mie.fit: flat valleys, ill conditioning, non-convergence."""
