"""The package's own exceptions and the exit code each one maps to.

Library code raises these; only the CLI turns them into exit codes (see README, "Errors and exit
codes"). Every message is one line that states the condition, the offending value and, where
possible, the fix. A ``source`` (usually a file path) is prefixed to the message when given.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_CHECK_FAILED = 1
EXIT_USAGE = 2
EXIT_BAD_INPUT = 3
EXIT_FIT_FAILED = 4
EXIT_OUTPUT = 5
EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143


class ActuatorDesignError(Exception):
    """Base class of every error this package raises on purpose.

    Parameters
    ----------
    message : str
        One line: what is wrong, with the value, and how to fix it.
    source : str or os.PathLike, optional
        The file (or other input) the problem was found in; named first in the message.
    where : str, optional
        Where in the source: ``"line 12"``, ``"column 'force'"``, ``"row t1-rat1"``.
    """

    exit_code = EXIT_BAD_INPUT

    def __init__(self, message: str, *, source=None, where: str | None = None):
        self.message = " ".join(str(message).split())
        self.source = None if source is None else str(source)
        self.where = None if where is None else " ".join(str(where).split())
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """The message as printed by the CLI: ``source: where: message``."""
        parts = [p for p in (self.source, self.where) if p]
        return ": ".join(parts + [self.message])


class ValidationError(ActuatorDesignError, ValueError):
    """Input data or parameters are malformed, inconsistent or out of range (exit code 3)."""

    exit_code = EXIT_BAD_INPUT


class InputFileError(ValidationError):
    """An input file cannot be read or parsed: missing, unreadable, empty, binary, malformed."""


class UnitError(ValidationError):
    """A column's unit is missing, unknown or of the wrong dimension."""


class FitError(ActuatorDesignError, RuntimeError):
    """A fit could not produce a trustworthy result: infeasible bounds, solver failure (exit 4)."""

    exit_code = EXIT_FIT_FAILED


class OutputError(ActuatorDesignError, OSError):
    """An output cannot be written: missing or read-only directory, would overwrite (exit 5)."""

    exit_code = EXIT_OUTPUT


class UsageError(ActuatorDesignError):
    """The command line asks for something contradictory or unknown (exit code 2)."""

    exit_code = EXIT_USAGE


class ParameterError(UsageError, ValueError):
    """A setting given to the library is out of its range (a tolerance that is negative, a coverage
    above 1, an empty range); on the command line it is an option's value, so exit code 2."""
