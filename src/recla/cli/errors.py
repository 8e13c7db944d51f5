"""How the command line words the library's errors: option names, file paths, advice.

The library locates an error by parameter, model, file and dataset
(:class:`recla.errors.ReclaError`). A command knows which option set each parameter and which
file holds each model; :func:`describe` turns the error into the one line the user reads,
with advice where a change of options would help.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from recla.checks import ModelWarning
from recla.errors import ReclaError
from recla.reanalysis.predict import ReorderedModesWarning

OPTIONS: Mapping[str, str] = {
    "n_modes": "--modes",
    "fmax": "--fmax",
    "zeta": "--zeta",
    "static": "--static",
    "method": "--method",
    "damping": "--damping",
    "window": "--window",
    "initial": "--initial",
    "pair_basis": "--pair-basis",
    "storage": "--store",
    "export": "--op4/--csv",
    "pyyeti": "pyyeti",
    "srs_q": "--srs-q",
    "srs_band": "--srs-band",
    "srs_rows": "--srs-rows",
    "worst": "--worst",
    "reference": "--reference",
    "n_free": "--free-modes",
    "se": "--se",
    "units": "--units",
    "envelope": "--envelope",
    "size": "--size",
    "case_set": "--case-set",
    "workers": "--workers",
    "dof": "--dof",
    "scheduler": "--scheduler",
}
"""The option that sets each library parameter."""

ADVICE: Mapping[tuple[str, str], str] = {
    ("parameter", "damping"): "use --damping modal",
    ("dataset", "/residual"): "the vendor writes it with `recla cla --residual-flexibility`",
    ("parameter", "pair_basis"): "pair on --pair-basis mass, or give both components the matrix",
    ("dataset", "/@units"): "import both models with the same --units",
    ("dataset", "/rigid"): "write it again with this recla (cla or reanalyze), or compare "
                           "without --elastic",
    ("parameter", "srs"): "install it, or leave the spectra out with --no-srs",
}
"""Advice added to an error, by the kind and name of what it locates."""


WARNING_ADVICE: Mapping[type[Warning], str] = {
    ReorderedModesWarning: "use --pair mac",
}
"""Advice added to a warning, by its category."""


def describe_warning(
    message: Warning | str, category: type[Warning], files: Mapping[str, Path | str] | None = None
) -> str:
    """The one line a command prints for a warning, with advice where there is some.

    A warning about a dataset of a model (:class:`recla.checks.ModelWarning`) names the file
    that holds the model, where ``files`` (model name to path) knows it.
    """
    text = f"{message}"
    if isinstance(message, ModelWarning) and message.model in (files or {}):
        text = f"{(files or {})[message.model]}:{message.dataset}: {message.problem}"
    advice = WARNING_ADVICE.get(category)
    return f"{text}; {advice}" if advice else text


def describe(
    error: ReclaError, files: Mapping[str, Path | str] | None = None, context: str = ""
) -> str:
    """The one line a command prints for ``error``.

    Parameters
    ----------
    error : ReclaError
    files : mapping of model name to path, optional
        Which file holds each model the command read (``{"main": "lv.h5", ...}``).
    context : str
        Where to place an error that names neither a file nor a known model (the inputs of
        the command, e.g. ``"cla.h5 + sc.h5"``).
    """
    files = files or {}
    location = error.location
    if location.parameter is not None:
        option = OPTIONS.get(location.parameter)
        if option is not None:
            text = f"{option}: {error.problem}" + (f" ({context})" if context else "")
        else:
            text = f"{context + ': ' if context else ''}{location.parameter}: {error.problem}"
        advice = ADVICE.get(("parameter", location.parameter))
    else:
        dataset = location.dataset or ""
        file = location.file
        if file is None and location.model is not None and location.model in files:
            file = str(files[location.model])
        if file is not None:
            where = f"{file}:{dataset}" if dataset else file
        elif location.model is not None:
            where = f"{context + ': ' if context else ''}{location.model} {dataset}".rstrip()
        else:
            where = f"{context}:{dataset}" if context and dataset else context or dataset
        text = f"{where}: {error.problem}" if where else error.problem
        advice = ADVICE.get(("dataset", dataset))
    return f"{text}; {advice}" if advice else text
