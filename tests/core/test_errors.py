"""The errors' structured fields, and how the command line words them."""

from __future__ import annotations

import pytest

from recla.checks import fault
from recla.cli.errors import describe
from recla.errors import InputError, NumericalError, ReclaError, inside, within


def test_an_error_reads_location_then_problem():
    error = InputError("is not symmetric", file="lv.h5", dataset="/K")
    assert str(error) == "lv.h5:/K: is not symmetric"
    assert (error.file, error.dataset, error.parameter) == ("lv.h5", "/K", None)
    assert str(InputError("must be positive", parameter="fmax")) == "fmax: must be positive"
    error = InputError("has no mass", model="changed", dataset="/M")
    assert str(error) == "changed /M: has no mass"


def test_fault_routes_paths_to_datasets_and_names_to_parameters():
    assert fault("/loads/a/time", "bad").dataset == "/loads/a/time"
    assert fault("n_modes", "bad").parameter == "n_modes"


def test_within_fills_only_unset_fields_and_keeps_the_type():
    with pytest.raises(NumericalError) as caught, within(model="fe", file="x.h5"):
        raise NumericalError("K_oo is singular", file="sc.h5", dataset="/K")
    assert (caught.value.file, caught.value.model) == ("sc.h5", "fe")
    assert isinstance(caught.value, ReclaError) and isinstance(caught.value, ArithmeticError)


def test_inside_prefixes_the_dataset_but_not_a_parameter():
    with pytest.raises(InputError) as caught, inside("/component"):
        raise InputError("modes are not mass-normalised", dataset="/M")
    assert caught.value.dataset == "/component/M"
    with pytest.raises(InputError) as caught, inside("/component"):
        raise InputError("is negative", parameter="zeta")
    assert caught.value.dataset is None and caught.value.parameter == "zeta"


def test_the_cli_names_options_files_and_adds_advice():
    files = {"package": "cla.h5", "changed": "sc2.h5"}
    error = InputError("asked for 0 modes; need at least 1", parameter="n_modes")
    assert describe(error, files) == "--modes: asked for 0 modes; need at least 1"
    error = InputError("is not mass-normalised", model="changed", dataset="/M")
    assert describe(error, files) == "sc2.h5:/M: is not mass-normalised"
    error = NumericalError("the projected damping is indefinite", parameter="damping")
    assert describe(error, files).endswith("; use --damping modal")
    error = InputError("is missing", model="package", dataset="/residual")
    assert "cla.h5:/residual: is missing; " in describe(error, files)
    assert "--residual-flexibility" in describe(error, files)
