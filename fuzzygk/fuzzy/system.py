"""The Fuzzy-GK turn controller as a Mamdani fuzzy inference system (paper section 4).

"Due to the large number of fuzzy sets considered, the traditional Mamdani inference
method was chosen ..., using the max-min operation to compose the algorithm. The
fuzzy inference system integrates the obstacle distance (including front, left
front, and right front), the angle between the direction of the target point and
the direction of motion, the distance to the target point, and the previous
direction turn. The output is the angle of the next turn."

:class:`FuzzySystem` wraps a declared rule base (``rulebase.toml``) compiled to
arrays and evaluated by a numba kernel. :meth:`FuzzySystem.evaluate` returns every
internal (memberships, rule strengths, aggregated output set) as an
:class:`Evaluation`; :meth:`FuzzySystem.evaluate_buffers` is the planner's
allocation-free fast path, in arrays the caller owns (:meth:`FuzzySystem.buffers`).
The system itself is read-only, so threads may share it. The output is never NaN:
when no rule fires or an input is NaN the crisp value is 0.0 and the status says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import InputError
from . import _kernel
from .rulebase import OPERATORS, Rulebase, compile_rulebase, load_rulebase, parse_rulebase

#: Status names, indexed by the kernel's status codes.
STATUS_NAMES = ("ok", "no_rule_fired", "nan_input")
STATUS_OK = _kernel.STATUS_OK
STATUS_NO_RULE_FIRED = _kernel.STATUS_NO_RULE_FIRED
STATUS_NAN_INPUT = _kernel.STATUS_NAN_INPUT


def default_rulebase_path() -> Path:
    """The packaged rule base, ``fuzzygk/fuzzy/rulebase.toml``."""
    return Path(str(resources.files("fuzzygk.fuzzy").joinpath("rulebase.toml")))


@dataclass(frozen=True, eq=False)
class Evaluation:
    """One evaluation of the fuzzy system, every stage kept (arrays are read-only).

    Attributes
    ----------
    inputs : (n_inputs,) float64
        The crisp inputs as given (before clipping to the universes).
    memberships : (n_terms,) float64
        Membership degree of every input term, order of :attr:`FuzzySystem.term_names`.
    strengths : (n_rules,) float64
        Firing strength of every rule, order of :attr:`FuzzySystem.rule_names`.
    aggregated : (n_out,) float64
        Aggregated output set on :attr:`FuzzySystem.output_universe`.
    crisp : float
        Centroid of the aggregated set; 0.0 when ``status`` is not "ok".
    fired : bool
        ``status == "ok"``.
    status : str
        "ok", "no_rule_fired" or "nan_input".
    """

    inputs: np.ndarray
    memberships: np.ndarray
    strengths: np.ndarray
    aggregated: np.ndarray
    crisp: float
    fired: bool
    status: str

    @classmethod
    def from_status(cls, inputs, memberships, strengths, aggregated, crisp, status: int):
        """The evaluation of a kernel's arrays and status code (``STATUS_OK`` etc.):
        ``fired`` and ``status`` follow from the code."""
        fired = status == STATUS_OK
        return cls(inputs, memberships, strengths, aggregated, crisp, fired, STATUS_NAMES[status])


@dataclass(frozen=True, eq=False)
class Buffers:
    """The arrays of one caller's evaluations (:meth:`FuzzySystem.buffers`).

    Attributes
    ----------
    inputs : (n_inputs,) float64
        Written by the caller, in :attr:`FuzzySystem.input_names` order.
    memberships, strengths, aggregated : (n_terms,), (n_rules,), (n_out,) float64
        Written by each evaluation, as in :class:`Evaluation`.
    work : (W,) float64
        The kernel's scratch (output cuts and the joined centroid points).
    flat : (n_inputs + n_terms + n_rules + n_out + W,) float64
        The one array all the others are views of, in that order: the kernel takes it
        whole (numba's dispatcher costs about 0.3 us per array argument).
    """

    inputs: np.ndarray
    memberships: np.ndarray
    strengths: np.ndarray
    aggregated: np.ndarray
    work: np.ndarray
    flat: np.ndarray


class FuzzySystem:
    """A compiled Mamdani system: min AND, max OR, min implication, max aggregation,
    centroid defuzzification.

    Build it with :meth:`from_toml` (or :meth:`from_text`). An instance holds only the
    compiled rule base, read-only, so one instance may serve any number of threads at
    once (the kernel releases the GIL): every call works in arrays of its caller's
    (:meth:`buffers`) or its own.

    Parameters
    ----------
    rulebase : Rulebase
        A validated declaration (:func:`fuzzygk.fuzzy.rulebase.load_rulebase`).
    """

    def __init__(self, rulebase: Rulebase):
        self._rb = rulebase
        self._c = c = compile_rulebase(rulebase)
        # the packed arrays are private and never written; they are not flagged read-only
        # only because numba's dispatcher takes a slow path for read-only arrays (~1 us)
        self._fdata, self._idata, self._work_size = _kernel.pack(c)
        for a in vars(c).values():
            if isinstance(a, np.ndarray):
                a.setflags(write=False)  # shared by every caller: read-only
        self._input_names = tuple(v.name for v in rulebase.inputs)
        self._term_names = tuple(f"{v.name}.{t.name}" for v in rulebase.inputs for t in v.terms)
        self._rule_names = tuple(r.name for r in rulebase.rules)
        self._rule_texts = tuple(r.text(rulebase.output.name) for r in rulebase.rules)
        universe = c.out_universe.copy()
        universe.setflags(write=False)
        self._universe = universe

    # ------------------------------------------------------------ construction

    @classmethod
    def from_toml(cls, path=None) -> FuzzySystem:
        """Load a rule base file (default: the packaged ``rulebase.toml``).

        Raises
        ------
        InputError
            Naming the file, the field or rule, and the problem.
        """
        return cls(load_rulebase(default_rulebase_path() if path is None else path))

    @classmethod
    def from_text(cls, text: str, source: str = "<string>") -> FuzzySystem:
        """Build from rule base TOML text; ``source`` names it in errors."""
        return cls(parse_rulebase(text, source=source))

    # ------------------------------------------------------------ description

    @property
    def rulebase(self) -> Rulebase:
        """The validated declaration."""
        return self._rb

    @property
    def compiled(self):
        """The :class:`~fuzzygk.fuzzy.rulebase.CompiledRulebase` the kernel evaluates."""
        return self._c

    @property
    def source(self) -> str:
        """Where the rule base came from (a path or ``<string>``)."""
        return self._rb.source

    @property
    def toml_text(self) -> str:
        """The rule base file's raw text (for a recorder to attach)."""
        return self._rb.text

    @property
    def input_names(self) -> list[str]:
        """Input names in the order :meth:`evaluate` expects them."""
        return list(self._input_names)

    @property
    def output_name(self) -> str:
        return self._rb.output.name

    @property
    def term_names(self) -> list[str]:
        """``"INPUT.term"`` for every input term, in kernel (membership array) order."""
        return list(self._term_names)

    @property
    def rule_names(self) -> list[str]:
        return list(self._rule_names)

    @property
    def rule_texts(self) -> list[str]:
        """``"IF F is near AND ... THEN TURN is left_big"`` for every rule."""
        return list(self._rule_texts)

    @property
    def output_universe(self) -> np.ndarray:
        """(n_out,) float64, read-only: the samples of :attr:`Evaluation.aggregated`."""
        return self._universe

    @property
    def n_inputs(self) -> int:
        return len(self._input_names)

    @property
    def n_terms(self) -> int:
        return len(self._term_names)

    @property
    def n_rules(self) -> int:
        return len(self._rule_names)

    @property
    def n_out(self) -> int:
        return int(self._universe.size)

    def as_dict(self) -> dict:
        """The declaration as JSON-able data (for the run configuration record)."""

        def var(v):
            return {
                "name": v.name,
                "purpose": v.purpose,
                "universe": [v.universe[0], v.universe[1]],
                "samples": v.samples,
                "terms": [{"name": t.name, "mf": t.mf, "params": list(t.params)} for t in v.terms],
            }

        out = {
            "inputs": [var(v) for v in self._rb.inputs],
            "output": var(self._rb.output),
            "rules": [
                {
                    "name": r.name,
                    "if": [[v, t, bool(neg)] for v, t, neg in r.antecedent],
                    "then": r.consequent,
                    "text": text,
                    "purpose": r.purpose,
                }
                for r, text in zip(self._rb.rules, self._rule_texts)
            ],
        }
        out.update(OPERATORS)
        return out

    # ------------------------------------------------------------ evaluation

    def evaluate(self, inputs) -> Evaluation:
        """Evaluate once and keep every stage.

        Parameters
        ----------
        inputs : (n_inputs,) array_like of float, or mapping name -> float
            Crisp inputs in :attr:`input_names` order. Values outside a universe are
            clipped to it; NaN gives status "nan_input".

        Returns
        -------
        Evaluation

        Raises
        ------
        InputError
            When ``inputs`` has the wrong length, unknown names or non-numbers.
        """
        x = self._check_inputs(inputs)
        memberships = np.zeros(self.n_terms)
        strengths = np.zeros(self.n_rules)
        aggregated = np.zeros(self.n_out)
        crisp, code = self.evaluate_into(x, memberships, strengths, aggregated)
        for a in (x, memberships, strengths, aggregated):
            a.setflags(write=False)
        return Evaluation.from_status(x, memberships, strengths, aggregated, crisp, code)

    def buffers(self) -> Buffers:
        """Fresh arrays for :meth:`evaluate_buffers`: one set per caller (per plan, per
        thread); never share a set between threads."""
        spans, size = _kernel.flat_layout(self._idata, self._work_size)
        flat = np.zeros(size)
        inputs, memberships, strengths, aggregated, work = (flat[i:j] for i, j in spans)
        return Buffers(inputs, memberships, strengths, aggregated, work, flat)

    def evaluate_buffers(self, b: Buffers) -> tuple[float, int]:
        """The planner's fast path: evaluate ``b.inputs`` into ``b``'s arrays, allocate
        nothing, check nothing (``b`` must come from :meth:`buffers`).

        Returns
        -------
        crisp, status : float, int
            As :meth:`evaluate_into`.
        """
        return _kernel.evaluate_flat(self._fdata, self._idata, b.flat)

    def flat_arguments(self, b: Buffers) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The arguments of :meth:`evaluate_buffers`'s kernel for ``b``:
        ``fuzzygk.fuzzy._kernel.evaluate_flat(*args)`` is ``evaluate_buffers(b)`` (a
        caller that evaluates once a step keeps them, and saves the method's call)."""
        return self._fdata, self._idata, b.flat

    def evaluate_into(
        self, inputs, memberships, strengths, aggregated, work=None
    ) -> tuple[float, int]:
        """Fill the caller's arrays; no checks.

        ``inputs`` must be a C-contiguous (n_inputs,) float64 array and the outputs
        writable C-contiguous float64 arrays of shapes (n_terms,), (n_rules,) and (n_out,).
        ``work`` is the kernel's scratch (``buffers().work``); without it one is allocated
        for this call.

        Returns
        -------
        crisp : float
            The turn / max_rotation; 0.0 unless ``status == STATUS_OK``.
        status : int
            ``STATUS_OK`` (0), ``STATUS_NO_RULE_FIRED`` (1) or ``STATUS_NAN_INPUT`` (2);
            the name is ``STATUS_NAMES[status]``.
        """
        if work is None:
            work = np.empty(self._work_size)
        return _kernel.evaluate_packed(
            inputs, self._fdata, self._idata, memberships, strengths, aggregated, work
        )

    def _check_inputs(self, inputs) -> np.ndarray:
        where = f"{self.source} inputs"
        if isinstance(inputs, dict):
            unknown = sorted(set(inputs) - set(self._input_names))
            missing = [n for n in self._input_names if n not in inputs]
            if unknown or missing:
                raise InputError(
                    f"inputs must name exactly {', '.join(self._input_names)}"
                    + (f"; unknown {unknown}" if unknown else "")
                    + (f"; missing {missing}" if missing else ""),
                    source=where,
                )
            inputs = [inputs[n] for n in self._input_names]
        try:
            x = np.array(inputs, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"inputs must be numbers, got {inputs!r}", source=where) from None
        if x.shape != (self.n_inputs,):
            raise InputError(
                f"expected {self.n_inputs} inputs ({', '.join(self._input_names)}), "
                f"got shape {x.shape}",
                source=where,
            )
        return x

    def __repr__(self) -> str:
        return (
            f"FuzzySystem({self.source!r}: {self.n_inputs} inputs, {self.n_terms} terms, "
            f"{self.n_rules} rules, {self.n_out} output samples)"
        )
