"""The one list of configured analyses, and running them on one built model.

Each entry of :data:`ANALYSES` is an :class:`Analysis`: whether an assembly
configures it, how to run it on a model already built, and how to show and
store its result (text lines for the terminal, CSV files with units, a group
of the report's HDF5 file, an HTML section with its figures). The command
line, the HTML report (:func:`masst.report.html.write_report`) and the batch
runner (:mod:`masst.batch`) all loop over this list, so a number shows the
same wherever it appears.

Adding an analysis: one module in :mod:`masst.analyses` with its spec, ``run``
and writers, one entry here, its options in the assembly schema and parser
(:mod:`masst.loader.analysis_spec`), and tests.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..core.system import System
from . import gvi, modes, modes_sweep, responses, stability
from .gvi import GVISpec, NbRevSpec
from .modes_sweep import ModesSweepSpec
from .stability import LoopSpec
from .sweep import SweepSpec, with_parameters

__all__ = ["Analysis", "AnalysisSpec", "AnalysisResults", "ANALYSES", "analysis", "run_analyses"]


@dataclass(frozen=True)
class AnalysisSpec:
    """All configured analyses of an assembly; absent ones are None (or empty)."""

    sweep: SweepSpec = field(default_factory=SweepSpec)
    nb_rev: NbRevSpec | None = None
    gvi: GVISpec | None = None
    loops: tuple[LoopSpec, ...] = ()
    modes_sweep: ModesSweepSpec | None = None


@dataclass(frozen=True)
class Analysis:
    """One configured analysis: its module's ``run`` and writers.

    Attributes
    ----------
    name : str
        Key of its result in :class:`AnalysisResults`.
    title : str
    configured : callable
        ``(assembly) -> bool``.
    module : module
        Defines ``run(assembly, model, parameters) -> result`` on a model built
        from the assembly with ``parameters``; ``lines(result, assembly) -> list
        of str`` (the terminal table); ``write_csv(result, folder) -> file names``;
        ``write_h5(result, h5py group)``; ``html(result, assembly) -> str`` (the
        text of its section of the report page) and, where it has figures,
        ``figure_jobs(result, assembly)`` (a list of
        :class:`~masst.report.drawing.FigureJob`, shown after the text).
    """

    name: str
    title: str
    configured: Callable[[Any], bool]
    module: Any

    def run(self, asm, model: System, parameters: Mapping | None = None, response=None):
        """The analysis on ``model`` (built from ``asm`` with ``parameters``).

        ``response``: the model's sweep this analysis would compute, already computed
        (analyses that sweep take it as ``run(..., response=)``).
        """
        if response is None:
            return self.module.run(asm, model, parameters)
        return self.module.run(asm, model, parameters, response=response)

    def lines(self, result, asm) -> list[str]:
        """Text table of ``result``."""
        return self.module.lines(result, asm)

    def write_csv(self, result, folder) -> list[str]:
        """CSV files of ``result`` in ``folder``; returns their names."""
        return self.module.write_csv(result, folder)

    def write_h5(self, result, group) -> None:
        """Datasets of ``result`` in an open HDF5 group."""
        self.module.write_h5(result, group)

    def html(self, result, asm) -> str:
        """Report section of ``result``: its text (its figures: :meth:`figures`)."""
        return self.module.html(result, asm)

    def figures(self, result, asm) -> list:
        """The figures of the report section of ``result``, to draw
        (:class:`~masst.report.drawing.FigureJob` objects, in page order)."""
        fn = getattr(self.module, "figure_jobs", None)
        return [] if fn is None else list(fn(result, asm))

    def prefetch(self, result) -> None:
        """Start computing what :meth:`html` will need of ``result`` in the background
        (the analyses with a ``prefetch(result)``), so that it overlaps the other
        sections' drawing."""
        fn = getattr(self.module, "prefetch", None)
        if fn is not None:
            fn(result)


#: The analyses of the report, in the order of its page.
ANALYSES: tuple[Analysis, ...] = (
    Analysis("gvi", "GVI with N_b/rev and the hub-load spectrum",
             lambda asm: asm.analysis.gvi is not None, gvi),
    Analysis("responses", "Frequency responses (no GVI configured)",
             lambda asm: asm.analysis.gvi is None, responses),
    Analysis("modes", "Modes of the assembled model", lambda asm: True, modes),
    Analysis("modes_sweep", "Modes versus a parameter",
             lambda asm: asm.analysis.modes_sweep is not None, modes_sweep),
    Analysis("stability", "Pilot-vehicle stability loops", lambda asm: bool(asm.analysis.loops),
             stability),
)


def analysis(name: str) -> Analysis:
    """The entry of :data:`ANALYSES` called ``name``.

    >>> analysis("modes").title
    'Modes of the assembled model'
    """
    for a in ANALYSES:
        if a.name == name:
            return a
    from ..errors import unknown_name

    raise unknown_name("analysis", name, [a.name for a in ANALYSES])


@dataclass(frozen=True, eq=False)
class AnalysisResults:
    """The results of the configured analyses of one assembly on one built model.

    Attributes
    ----------
    assembly : Assembly
        With its analyses following ``parameters`` (N_b/rev moves with a
        rotor-speed parameter).
    model : System
    parameters : dict
        The parameter overrides given (as given: numbers or strings with units).
    results : dict of str to object
        Analysis name -> result, in :data:`ANALYSES` order.
    """

    assembly: Any
    model: System
    parameters: dict
    results: dict

    def __contains__(self, name: str) -> bool:
        return name in self.results

    def __getitem__(self, name: str):
        return self.results[name]

    def items(self):
        """(Analysis, result) pairs in page order."""
        return [(analysis(n), r) for n, r in self.results.items()]

    @property
    def response(self):
        """The frequency response the report shows (GVI sweep, or the plain responses)."""
        if "gvi" in self.results:
            return self.results["gvi"].response
        return self.results["responses"].response


def run_analyses(asm, parameters: Mapping | None = None, *, model: System | None = None,
                 given: Mapping | None = None, names=None,
                 responses: Mapping | None = None, on_result=None) -> AnalysisResults:
    """Build ``asm`` once (unless ``model`` is given) and run every configured analysis on it.

    Parameters
    ----------
    asm : Assembly
    parameters : mapping, optional
        Parameter overrides.
    model : System, optional
        The model already built with ``parameters`` (not built again).
    given : mapping, optional
        Results already computed, by analysis name (not computed again; the
        batch runner passes what its cases computed).
    names : iterable of str, optional
        Run only these analyses (default: every configured one).
    responses : mapping, optional
        Sweeps of ``model`` already computed, by analysis name (the batch runner
        sweeps the models of a task together and passes each its ``gvi`` sweep).
    on_result : callable, optional
        ``on_result(analysis, result, assembly)`` as soon as each result is ready
        (the report starts drawing its figures while the next analysis runs).
    """
    parameters = dict(parameters or {})
    asm = with_parameters(asm, **parameters)
    given = dict(given or {})
    responses = dict(responses or {})
    if model is None:
        model = asm.build(**parameters)
    results = {}
    for a in ANALYSES:
        if (names is not None and a.name not in names) or not a.configured(asm):
            continue
        results[a.name] = given[a.name] if a.name in given else \
            a.run(asm, model, parameters, response=responses.get(a.name))
        if on_result is not None:
            on_result(a, results[a.name], asm)
    return AnalysisResults(asm, model, parameters, results)
