"""The Mamdani fuzzy inference system: kernel vs scikit-fuzzy, hand cases, errors, behaviour."""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import skfuzzy

from fuzzygk.errors import InputError
from fuzzygk.fuzzy import (
    STATUS_NAN_INPUT,
    STATUS_NO_RULE_FIRED,
    STATUS_OK,
    FuzzySystem,
    default_rulebase_path,
    load_rulebase,
)
from fuzzygk.fuzzy.reference import ReferenceSystem
from fuzzygk.fuzzy.rulebase import sample_mf, universe_grid

# Inputs in the controller's order: F LFN RFN LFE RFE HE DG PT
CLEAR = [6.0, 6.0, 6.0, 6.0, 6.0, 0.0, 10.0, 0.0]


@pytest.fixture(scope="module")
def system():
    return FuzzySystem.from_toml()


@pytest.fixture(scope="module")
def reference(system):
    return ReferenceSystem(system.rulebase)


def _same(a, b):
    """Kernel evaluation ``a`` equals reference evaluation ``b``."""
    assert a.status == b.status
    np.testing.assert_array_equal(a.memberships, b.memberships)
    np.testing.assert_array_equal(a.strengths, b.strengths)
    np.testing.assert_array_equal(a.aggregated, b.aggregated)
    assert abs(a.crisp - b.crisp) <= 1e-9


# ------------------------------------------------------------------ vs scikit-fuzzy


def test_kernel_matches_scikit_fuzzy_on_random_inputs(system, reference):
    rng = np.random.default_rng(20240611)
    c = system.compiled
    lo = np.array([c.grid[c.grid_start[i]] for i in range(system.n_inputs)])
    hi = np.array([c.grid[c.grid_start[i + 1] - 1] for i in range(system.n_inputs)])
    span = hi - lo
    statuses = set()
    for _ in range(1000):
        # 20 % beyond the universes on both sides; some inputs exactly on a sample
        # point or a breakpoint, some infinite.
        x = rng.uniform(lo - 0.2 * span, hi + 0.2 * span)
        for i in range(system.n_inputs):
            r = rng.random()
            if r < 0.15:
                x[i] = rng.choice(c.grid[c.grid_start[i] : c.grid_start[i + 1]])
            elif r < 0.18:
                x[i] = rng.choice([np.inf, -np.inf])
        a = system.evaluate(x)
        b = reference.evaluate(x)
        _same(a, b)
        statuses.add(a.status)
    assert statuses == {"ok"}


def test_out_of_universe_inputs_are_clipped(system):
    below = system.evaluate([-3.0, -1.0, -1e9, -np.inf, -0.5, -10.0, -5.0, -2.0])
    at = system.evaluate([0.0, 0.0, 0.0, 0.0, 0.0, -math.pi, 0.0, -1.0])
    np.testing.assert_array_equal(below.memberships, at.memberships)
    assert below.crisp == at.crisp
    assert below.inputs[0] == -3.0  # the Evaluation keeps the inputs as given
    above = system.evaluate([7.0, 1e9, np.inf, 6.5, 60.0, 4.0, 25.0, 1.5])
    top = system.evaluate([6.0, 6.0, 6.0, 6.0, 6.0, math.pi, 20.0, 1.0])
    np.testing.assert_array_equal(above.memberships, top.memberships)
    assert above.crisp == top.crisp


def test_fixed_rule_order_reference_equals_stock_scikit_fuzzy(system, reference):
    stock = ReferenceSystem(system.rulebase, fixed_order=False)
    for x in ([0.5, 6.0, 0.5, 6.0, 0.5, 0.0, 10.0, 0.0], [3.0, 1.2, 5.0, 2.0, 4.4, -0.7, 3.0, 0.4]):
        _same(reference.evaluate(x), stock.evaluate(x))


def test_sampled_membership_tables_are_scikit_fuzzys(system):
    rb = system.rulebase
    for var in (*rb.inputs, rb.output):
        x = universe_grid(var)
        assert x[0] == var.universe[0] and x[-1] == var.universe[1]
        assert np.all(np.diff(x) > 0)
        for t in var.terms:
            sk = getattr(skfuzzy, t.mf)(x, np.asarray(t.params))
            np.testing.assert_array_equal(sample_mf(x, t.mf, t.params), sk)


def test_output_universe_is_201_even_samples(system):
    u = system.output_universe
    assert u.shape == (201,)
    np.testing.assert_allclose(u, np.linspace(-1.0, 1.0, 201), rtol=0, atol=1e-15)
    assert not u.flags.writeable


# ------------------------------------------------------------------ hand-computed


def _tiny(low="[0.0, 0.0, 2.0, 6.0]", high="[4.0, 8.0, 10.0, 10.0]") -> str:
    return f"""
[[inputs]]
name = "X"
universe = [0.0, 10.0]
samples = 11
terms = [
    {{ name = "low", mf = "trapmf", params = {low} }},
    {{ name = "high", mf = "trapmf", params = {high} }},
]

[output]
name = "Y"
universe = [0.0, 10.0]
samples = 11
terms = [
    {{ name = "small", mf = "trimf", params = [0.0, 0.0, 4.0] }},
    {{ name = "big", mf = "trimf", params = [6.0, 10.0, 10.0] }},
]

[[rules]]
name = "R01"
if = "X is low"
then = "small"
purpose = "low in, small out"

[[rules]]
name = "R02"
if = "X is high"
then = "big"
purpose = "high in, big out"
"""


def test_hand_computed_two_rules(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(_tiny())
    fs = FuzzySystem.from_toml(path)
    e = fs.evaluate([4.5])
    # low(4.5) = (6 - 4.5) / 4, high(4.5) = (4.5 - 4) / 4: exact in binary.
    np.testing.assert_array_equal(e.memberships, [0.375, 0.125])
    np.testing.assert_array_equal(e.strengths, [0.375, 0.125])
    np.testing.assert_array_equal(
        e.aggregated, [0.375, 0.375, 0.375, 0.25, 0, 0, 0, 0.125, 0.125, 0.125, 0.125]
    )
    # small cut at 3/8: flat on [0, 2.5], down to 0 at 4 -> area 39/32, moment 387/192;
    # big cut at 1/8: up from 6 to 6.5, flat to 10 -> area 15/32, moment 731/192.
    assert e.crisp == pytest.approx(559 / 162, rel=1e-13)
    assert e.status == "ok" and e.fired
    _same(e, ReferenceSystem(fs.rulebase).evaluate([4.5]))


def test_hand_computed_interpolation_between_samples(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(_tiny())
    fs = FuzzySystem.from_toml(path)
    e = fs.evaluate([2.5])  # between samples 2 and 3: low = 1 - 0.5 / 4
    np.testing.assert_array_equal(e.memberships, [0.875, 0.0])
    # small cut at 7/8: flat on [0, 0.5], down to 0 at 4.
    area = 0.5 * 0.875 + 0.5 * 3.5 * 0.875
    moment = 0.5 * 0.875 * 0.25 + 0.5 * 3.5 * 0.875 * (0.5 + 3.5 / 3)
    assert e.crisp == pytest.approx(moment / area, rel=1e-13)


def test_no_rule_fired_gives_status_and_zero(tmp_path):
    path = tmp_path / "gap.toml"
    path.write_text(_tiny(low="[0.0, 0.0, 2.0, 3.0]", high="[7.0, 8.0, 10.0, 10.0]"))
    fs = FuzzySystem.from_toml(path)
    e = fs.evaluate([5.0])
    assert (e.status, e.fired, e.crisp) == ("no_rule_fired", False, 0.0)
    assert not e.strengths.any() and not e.aggregated.any()
    ref = ReferenceSystem(fs.rulebase).evaluate([5.0])  # scikit-fuzzy drops its output
    assert ref.status == "no_rule_fired"
    m, s, a = np.ones(2), np.ones(2), np.ones(11)
    assert fs.evaluate_into(np.array([5.0]), m, s, a) == (0.0, STATUS_NO_RULE_FIRED)


def test_nan_input_gives_status_and_zero(system):
    x = np.array([2.0, 3.0, 1.5, 4.0, 2.2, np.nan, 8.0, 0.1])
    e = system.evaluate(x)
    assert (e.status, e.fired, e.crisp) == ("nan_input", False, 0.0)
    assert not e.strengths.any() and not e.aggregated.any()
    names = system.term_names
    he = [k for k, n in enumerate(names) if n.startswith("HE.")]
    assert len(he) == 5 and not e.memberships[he].any()
    # the other inputs' memberships are still reported
    ok = system.evaluate(np.where(np.isnan(x), 0.3, x))
    rest = [k for k in range(len(names)) if k not in he]
    np.testing.assert_array_equal(e.memberships[rest], ok.memberships[rest])
    m, s, a = np.empty(system.n_terms), np.empty(system.n_rules), np.empty(system.n_out)
    assert system.evaluate_into(x, m, s, a) == (0.0, STATUS_NAN_INPUT)


def test_evaluate_into_fills_the_same_numbers(system):
    x = np.array([1.7, 2.9, 0.8, 3.3, 1.1, -0.25, 4.0, -0.3])
    e = system.evaluate(x)
    m, s, a = np.full(system.n_terms, -1.0), np.full(system.n_rules, -1.0), np.full(201, -1.0)
    crisp, code = system.evaluate_into(x, m, s, a)
    assert (crisp, code) == (e.crisp, STATUS_OK)
    np.testing.assert_array_equal(m, e.memberships)
    np.testing.assert_array_equal(s, e.strengths)
    np.testing.assert_array_equal(a, e.aggregated)


def test_evaluate_buffers_fills_the_callers_buffers(system):
    x = np.array([1.7, 2.9, 0.8, 3.3, 1.1, -0.25, 4.0, -0.3])
    e = system.evaluate(x)
    b = system.buffers()
    assert b.work is not system.buffers().work  # a fresh set for every caller
    b.inputs[:] = x
    assert system.evaluate_buffers(b) == (e.crisp, STATUS_OK)
    np.testing.assert_array_equal(b.memberships, e.memberships)
    np.testing.assert_array_equal(b.strengths, e.strengths)
    np.testing.assert_array_equal(b.aggregated, e.aggregated)
    m, s, a = np.empty(system.n_terms), np.empty(system.n_rules), np.empty(system.n_out)
    assert system.evaluate_into(x, m, s, a, b.work) == (e.crisp, STATUS_OK)


def test_the_compiled_rule_base_is_read_only(system):
    c = system.compiled
    for name in ("grid", "term_table", "rule_terms", "out_mf", "out_used"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(c, name)[0] = 0


def test_one_system_on_four_threads_gives_the_serial_numbers(system):
    """The kernel releases the GIL: four threads evaluate the one shared system at once,
    each in buffers of its own, and get exactly the serial results."""
    rng = np.random.default_rng(7)
    xs = rng.uniform([0, 0, 0, 0, 0, -3, 0, -1], [6, 6, 6, 6, 6, 3, 20, 1], size=(4, 1500, 8))

    def run(batch):
        b = system.buffers()
        out = np.empty((len(batch), 1 + system.n_out))
        for k, x in enumerate(batch):
            b.inputs[:] = x
            out[k, 0] = system.evaluate_buffers(b)[0]
            out[k, 1:] = b.aggregated
        return out

    serial = [run(batch) for batch in xs]
    with ThreadPoolExecutor(max_workers=4) as pool:
        for _ in range(3):
            for got, want in zip(pool.map(run, xs), serial):
                np.testing.assert_array_equal(got, want)


# ------------------------------------------------------------------ bad rule bases

BAD = [
    ('if = "X is low"', 'if = "Q is low"', "rules[0] (R01).if", "unknown input 'Q'"),
    ('if = "X is low"', 'if = "X is tall"', "rules[0] (R01).if", "unknown term 'tall'"),
    ('if = "X is high"', 'if = "X is high OR X is low"', "rules[1] (R02).if", "OR is not"),
    ('then = "big"', 'then = "huge"', "rules[1] (R02).then", "unknown output term 'huge'"),
    ('purpose = "high in, big out"', "", "rules[1] (R02).purpose", "missing"),
    ("[4.0, 8.0, 10.0, 10.0]", "[8.0, 4.0, 10.0, 10.0]", "terms[1] (high).params", "non-decr"),
    ("[4.0, 8.0, 10.0, 10.0]", "[4.0, 8.0, 10.0, 12.0]", "terms[1] (high).params", "outside"),
    ("[4.0, 8.0, 10.0, 10.0]", "[4.0, 4.0, 10.0, 10.0]", "terms[1] (high).params", "vertical"),
    ("[4.0, 8.0, 10.0, 10.0]", "[4.0, 8.0, 10.0]", "terms[1] (high).params", "needs 4"),
    ('mf = "trapmf", params = [4.0', 'mf = "gbellmf", params = [4.0', "(high).mf", "gbellmf"),
    (
        'universe = [0.0, 10.0]\nsamples = 11\nterms = [\n    { name = "low"',
        'universe = [10.0, 0.0]\nsamples = 11\nterms = [\n    { name = "low"',
        "inputs[0] (X).universe",
        "lo < hi",
    ),
    ('name = "R02"', 'name = "R01"', "rules[1] (R01)", "used twice"),
    ('name = "R02"', 'name = "R02"\nweight = 2', "rules[1] (R02).weight", "unknown key"),
    ("[[rules]]", "[[rules]", None, "not valid TOML"),
]


@pytest.mark.parametrize(("old", "new", "field", "problem"), BAD)
def test_bad_rule_base_names_file_field_and_problem(tmp_path, old, new, field, problem):
    text = _tiny()
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1) if old != "[[rules]]" else text.replace(old, new))
    with pytest.raises(InputError) as info:
        FuzzySystem.from_toml(path)
    message = str(info.value)
    assert str(path) in message
    if field is not None:
        assert field in message
    assert problem in message


def test_missing_rule_base_file(tmp_path):
    with pytest.raises(InputError, match="cannot read rule base"):
        load_rulebase(tmp_path / "absent.toml")


def test_bad_inputs_are_input_errors(system):
    with pytest.raises(InputError, match="expected 8 inputs"):
        system.evaluate([1.0, 2.0])
    with pytest.raises(InputError, match="missing"):
        system.evaluate({"F": 1.0})
    named = dict(zip(system.input_names, CLEAR))
    assert system.evaluate(named).crisp == system.evaluate(CLEAR).crisp


# ------------------------------------------------------------------ description


def test_description_of_the_packaged_rule_base(system):
    assert system.input_names == ["F", "LFN", "RFN", "LFE", "RFE", "HE", "DG", "PT"]
    assert len(system.term_names) == system.n_terms == system.compiled.n_terms
    assert system.term_names[:3] == ["F.near", "F.medium", "F.far"]
    assert (system.n_terms, system.n_rules) == (25, 31)  # docs/design.md: 25 terms, 31 rules
    assert system.rule_names[0] == "R01"
    k = system.rule_names.index("R13")
    assert (
        system.rule_texts[k] == "IF F is near AND LFN is far AND RFN is near THEN TURN is left_big"
    )
    assert system.toml_text == default_rulebase_path().read_text()
    # the text it keeps (recorded as an attachment) is the system: read back, it evaluates
    # the same, bit for bit
    again = FuzzySystem.from_text(system.toml_text)
    assert again.evaluate(CLEAR).crisp == system.evaluate(CLEAR).crisp
    assert np.array_equal(again.evaluate(CLEAR).strengths, system.evaluate(CLEAR).strengths)
    d = json.loads(json.dumps(system.as_dict()))
    assert [v["name"] for v in d["inputs"]] == system.input_names
    assert d["output"]["universe"] == [-1.0, 1.0]
    assert d["rules"][0]["if"] == [["HE", "zero", False], ["F", "near", True]]
    assert all(r["purpose"] for r in d["rules"])
    assert (d["defuzzify"], d["and"], d["or"], d["implication"], d["aggregation"]) == (
        "centroid",
        "min",
        "max",
        "min",
        "max",
    )


# ------------------------------------------------------------------ behaviour


def test_blocked_ahead_with_free_left_turns_left(system):
    e = system.evaluate([0.5, 6.0, 0.5, 6.0, 0.5, 0.0, 10.0, 0.0])
    assert e.status == "ok" and e.crisp > 0.3


def test_blocked_ahead_with_free_right_turns_right(system):
    e = system.evaluate([0.5, 0.5, 6.0, 0.5, 6.0, 0.0, 10.0, 0.0])
    assert e.status == "ok" and e.crisp < -0.3


def test_target_to_the_right_in_the_clear_turns_right(system):
    for he in (-0.2, -0.6, -2.0):
        x = list(CLEAR)
        x[5] = he
        assert system.evaluate(x).crisp < 0, he


def test_target_to_the_left_in_the_clear_turns_left(system):
    x = list(CLEAR)
    x[5] = 0.6
    assert system.evaluate(x).crisp > 0


def test_aligned_and_clear_goes_straight(system):
    e = system.evaluate(CLEAR)
    assert e.status == "ok" and abs(e.crisp) < 1e-9
