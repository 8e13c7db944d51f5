"""Drawing and running fuzz cases: a case of the registry, then one corruption of one input,
fuzzed option values, or a bad output path; the oracle judges the run.

:func:`plans` is the hypothesis strategy, :class:`Fuzzer` runs plans against a workspace and
counts them. ``test_fuzz.py`` drives a fast subset in ``make test`` and the benchmark run.
"""

from __future__ import annotations

import itertools
import tempfile
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from cases import CASES, KINDS, OUTPUT_PROBLEMS, Case, Options
from corruptions import Corruption, corruptions, file_corruptions
from hypothesis import strategies as st
from oracle import Rules, judge
from workspace import Outcome, command_name, run, snapshot, stage


@dataclass(frozen=True)
class Plan:
    """One fuzz case: a registry case and exactly one thing changed."""

    case: Case
    corruption: Corruption | None = None
    options: Options = field(default_factory=dict)
    output_problem: str | None = None

    @property
    def kind(self) -> str:
        if self.corruption is not None:
            return f"corrupt:{self.corruption.kind}"
        if self.output_problem is not None:
            return "output path"
        return "options"

    def __repr__(self) -> str:  # what hypothesis prints for a failing case
        what = (self.corruption.describes if self.corruption else self.output_problem
                or dict(self.options))
        return f"Plan({self.case.name!r}: {what})"


def plans(files: Mapping[str, Path], cases: tuple[Case, ...] = CASES
          ) -> st.SearchStrategy[Plan]:
    """Every kind of fuzz case of ``cases`` over the workspace ``files``."""

    @st.composite
    def draw_plan(draw: st.DrawFn) -> Plan:
        case = draw(st.sampled_from(cases))
        kinds = []
        if case.inputs:
            kinds.append("corrupt")
        if case.options:
            kinds.append("options")
        if case.output is not None:
            kinds.append("output")
        kind = draw(st.sampled_from(kinds))
        if kind == "corrupt":
            role = draw(st.sampled_from(sorted(case.inputs)))
            path = files[case.inputs[role]]
            kind = KINDS[case.inputs[role]]
            others = tuple(files[name] for name in sorted(files) if KINDS.get(name) != kind)
            strategy = corruptions if case.hdf5 else file_corruptions
            corruption = draw(strategy(role, path, others))
            return Plan(case, corruption=corruption)
        if kind == "options":
            names = draw(st.lists(st.sampled_from(sorted(case.options)), min_size=1,
                                  max_size=len(case.options), unique=True))
            if "--modes" in names and "--fmax" in names:  # exclusive: argparse's own error
                names.remove(draw(st.sampled_from(["--modes", "--fmax"])))
            return Plan(case, options={n: draw(case.options[n]) for n in names})
        # A demo makes a missing parent folder and replaces a folder: only a file is refused.
        problems = OUTPUT_PROBLEMS if case.output != "demo-out" else ("an existing file",)
        if case.output is not None and "." not in case.output:  # a folder: one is replaced
            problems = (*(p for p in problems if p != "an existing file"), "a file")
        return Plan(case, output_problem=draw(st.sampled_from(problems)))

    return draw_plan()


class Fuzzer:
    """Runs plans against the workspace files; keeps the uncorrupted runs for reference."""

    def __init__(self, files: Mapping[str, Path], scratch: Path) -> None:
        self.files = files
        self.scratch = scratch
        self.counts: Counter[str] = Counter()
        self._baselines: dict[str, tuple[Outcome, Path | None, Path]] = {}
        self._serial = itertools.count()

    def folder(self, label: str) -> Path:
        return Path(tempfile.mkdtemp(prefix=f"{label}-", dir=self.scratch))

    def _run_in(self, case: Case, folder: Path, corruption: Corruption | None = None,
                equivalent: bool = False) -> tuple[Outcome, Path | None, dict[str, Path],
                                                   Path | None]:
        staged = stage(self.files, sorted(set(case.inputs.values())), folder)
        roles = {role: staged[name] for role, name in case.inputs.items()}
        if corruption is not None:
            edit = corruption.equivalent if equivalent else corruption.edit
            assert edit is not None
            edit(roles[corruption.role])
        out = folder / case.output if case.output else None
        return run(case.command_line(roles, out)), out, roles, out

    def baseline(self, case: Case) -> tuple[Outcome, Path | None, Path]:
        """The run on the uncorrupted inputs (once per case)."""
        if case.name not in self._baselines:
            folder = self.folder("baseline")
            outcome, out, _, _ = self._run_in(case, folder)
            assert outcome.status == 0, outcome.stderr
            self._baselines[case.name] = (outcome, out, folder)
        return self._baselines[case.name]

    def execute(self, plan: Plan) -> str:
        """Run one plan and judge it; returns ``"refused"`` or ``"answered"``."""
        case = plan.case
        folder = self.folder("case")
        staged = stage(self.files, sorted(set(case.inputs.values())), folder)
        roles = {role: staged[name] for role, name in case.inputs.items()}
        out = folder / case.output if case.output else None
        blamed: list[str] = []
        if plan.corruption is not None:
            plan.corruption.edit(roles[plan.corruption.role])
            named = roles.values() if case.blame_any_input else [roles[plan.corruption.role]]
            blamed = [f"{path}:" if plan.corruption.target else str(path) for path in named]
        elif plan.output_problem is not None:
            out = self._bad_output(plan.output_problem, folder, out, roles)
            blamed = [str(out)]
        else:
            blamed = list(plan.options)
        before = snapshot(folder)
        outcome = run(case.command_line(roles, out, plan.options))
        rules = Rules(command=command_name(case.argv), folder=folder, inputs=roles,
                      output=out if outcome.status == 0 else None, blamed=blamed,
                      before=before)
        if plan.output_problem == "an input":
            rules = Rules(command=rules.command, folder=folder, inputs=roles, output=None,
                          blamed=blamed, before=before)
        equivalent = None
        if plan.corruption is not None and plan.corruption.equivalent is not None:
            corruption = plan.corruption

            def equivalent() -> tuple[Outcome, Path | None, Path]:
                other = self.folder("equivalent")
                outcome, output, _, _ = self._run_in(case, other, corruption, equivalent=True)
                return outcome, output, other

        verify = None
        swapped = plan.corruption is not None and plan.corruption.kind == "swap"
        # A precision change of a stdout answer is judged against the equivalent float64 run.
        equivalent_stdout = equivalent is not None and case.output is None
        always = case.verify_always and not equivalent_stdout
        if (plan.options or swapped or always) and case.verify is not None:
            check = case.verify

            def verify(outcome: Outcome) -> None:
                check(outcome, plan.options, roles, self.files, out)

        verdict = judge(outcome, rules, plan.corruption, lambda: self.baseline(case),
                        equivalent, verify)
        if plan.options and case.verify is None and verdict == "answered":
            raise AssertionError(f"{plan!r} answered but the case has no verify")
        self.counts[f"{case.name} / {plan.kind} / {verdict}"] += 1
        self.counts["total"] += 1
        return verdict

    def _bad_output(self, problem: str, folder: Path, out: Path | None,
                    roles: Mapping[str, Path]) -> Path:
        assert out is not None
        if problem == "missing directory":
            return folder / "nowhere" / out.name
        if problem == "a directory":
            out.mkdir()
            return out
        if problem == "an input":
            return next(iter(roles.values()))
        if problem == "a file":  # where a folder goes: refused
            out.write_bytes(b"not a folder\n")
            return out
        out.write_bytes(b"an older output\n")  # "an existing file": replaced on success
        return out
