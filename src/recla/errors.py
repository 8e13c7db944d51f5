"""The errors recla raises, with structured fields that say what is at fault.

Every error of the library is a :class:`ReclaError`. Its fields locate the fault in terms the
library knows; the command line turns them into the user's terms (an option name, a file
path) and adds advice:

============  ===============================================================================
field         meaning
============  ===============================================================================
problem       one line saying what is wrong, with the offending number
parameter     the name of a function parameter at fault (``"n_modes"``, ``"damping"``)
model         which model the dataset belongs to (``"component"``, ``"changed"``, ``"main"``,
              ``"package"``, ``"fe"``), when no file is known
file          the file at fault, when a reader raised the error
dataset       the path of the offending dataset or attribute inside the model or file
              (``"/K"``, ``"/recovery/dtm/matrix"``, ``"/@n_modes"``)
============  ===============================================================================

Two kinds are told apart: :class:`InputError` (the data or an argument is wrong; the user must
change it) and :class:`NumericalError` (valid data on which a computation cannot proceed, for
example a singular factor or an indefinite projected damping).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Literal

Model = Literal["fe", "component", "changed", "original", "main", "package", "result", "system"]
"""The models an error can name when it does not know their file."""


@dataclass(frozen=True)
class Location:
    """Where an error lies: a parameter, or a dataset of a model or file.

    Attributes
    ----------
    parameter : str or None
        A function parameter at fault.
    model : str or None
        The model holding ``dataset`` (see :data:`Model`).
    file : str or None
        The file holding ``dataset``.
    dataset : str or None
        A path inside the model or file, starting with ``/``.
    """

    parameter: str | None = None
    model: str | None = None
    file: str | None = None
    dataset: str | None = None

    def __str__(self) -> str:
        if self.parameter is not None:
            return self.parameter
        where = self.dataset or ""
        if self.file is not None:
            return f"{self.file}:{where}" if where else self.file
        if self.model is not None:
            return f"{self.model} {where}".rstrip()
        return where


class ReclaError(Exception):
    """The base of every error recla raises on purpose.

    Parameters
    ----------
    problem : str
        One line saying what is wrong.
    parameter, model, file, dataset : str, optional
        Where the fault lies (see :class:`Location`).
    """

    def __init__(
        self,
        problem: str,
        *,
        parameter: str | None = None,
        model: str | None = None,
        file: str | None = None,
        dataset: str | None = None,
    ) -> None:
        self.problem = problem
        self.location = Location(parameter, model, file, dataset)
        super().__init__(self.message)

    @property
    def message(self) -> str:
        """``location: problem``, or the problem alone when nothing is located."""
        where = str(self.location)
        return f"{where}: {self.problem}" if where else self.problem

    def __str__(self) -> str:
        return self.message

    @property
    def where(self) -> str:
        """The location as text: ``file:dataset``, ``model dataset`` or the parameter."""
        return str(self.location)

    @property
    def parameter(self) -> str | None:
        """The parameter at fault, if any."""
        return self.location.parameter

    @property
    def model(self) -> str | None:
        """The model at fault, if any."""
        return self.location.model

    @property
    def file(self) -> str | None:
        """The file at fault, if any."""
        return self.location.file

    @property
    def dataset(self) -> str | None:
        """The dataset at fault, if any."""
        return self.location.dataset

    def located(self, **fields: str | None) -> ReclaError:
        """The same error (same type) with some location fields replaced."""
        return self._with(replace(self.location, **fields))

    def filled(self, **fields: str | None) -> ReclaError:
        """The same error with the location fields it leaves unset taken from ``fields``."""
        unset = {k: v for k, v in fields.items() if getattr(self.location, k) is None}
        return self.located(**unset)

    def under(self, prefix: str) -> ReclaError:
        """The same error with its dataset path prefixed (a model stored in a group)."""
        if self.parameter is not None or not prefix:
            return self
        return self.located(dataset=prefix.rstrip("/") + (self.dataset or ""))

    def _with(self, location: Location) -> ReclaError:
        return type(self)(
            self.problem,
            parameter=location.parameter,
            model=location.model,
            file=location.file,
            dataset=location.dataset,
        )


@contextmanager
def within(**fields: str | None) -> Iterator[None]:
    """Fill the unset location fields of any :class:`ReclaError` raised in the block.

    ``with within(model="changed"): check_craig_bampton(cb)`` names the model in every error
    of the check, without passing it down.
    """
    try:
        yield
    except ReclaError as error:
        raise error.filled(**fields) from None


@contextmanager
def inside(group: str) -> Iterator[None]:
    """Prefix the dataset of any :class:`ReclaError` raised in the block with ``group``.

    A model stored in a group of a larger file (a package's ``/component``) is checked with
    paths relative to itself; this names them in the file.
    """
    try:
        yield
    except ReclaError as error:
        raise error.under(group) from None


class InputError(ReclaError, ValueError):
    """Bad input: a file, a model or an argument that the user must change."""


class NumericalError(ReclaError, ArithmeticError):
    """Valid input on which a computation cannot proceed (a singular or indefinite matrix)."""
