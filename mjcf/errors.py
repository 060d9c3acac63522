"""Error base shared by every bondbench package: the CLI turns these into one-line messages."""


class BondbenchError(Exception):
    """An error a user can act on; ``str(err)`` is the whole one-line message (file, element, signal, time)."""


class ModelFileError(BondbenchError):
    """An MJCF file that does not exist, does not parse, does not compile or breaks the model contract."""


class SimulationError(BondbenchError):
    """A simulation that diverged or produced NaN/inf: names the model, the time and what went bad."""
