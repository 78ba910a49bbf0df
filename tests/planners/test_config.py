"""The planner-configuration type: ``NAME:KEY=VALUE`` parsing, labels, declared option ranges."""

import dataclasses

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from nspmr.cli import main
from nspmr.core.errors import InputError, OptionError
from nspmr.planners import MAX_RAYS, PLANNERS, PlannerConfig, make_planner
from nspmr.planners.options import option_fields, spec_of


def test_parse_and_label_round_trip():
    c = PlannerConfig.parse("nspmr:forget_after=5:rule_ii=false")
    assert c.name == "nspmr" and c.as_dict() == {"forget_after": 5, "rule_ii": False}
    assert c.label() == "nspmr:forget_after=5:rule_ii=false"
    assert PlannerConfig.parse(c.label()) == c
    assert PlannerConfig.parse("nspmr:rule_ii=false:forget_after=5") == c   # order does not matter
    assert PlannerConfig.parse("dstar-lite:cell=none").as_dict() == {"cell": None}
    assert PlannerConfig.from_json("nspmr", c.options_json()) == c
    planner = c.build(step=0.4, sensor_range=2.0)
    assert (planner.forget_after, planner.rule_ii, planner.step) == (5, False, 0.4)


def test_every_option_declares_a_type_and_range():
    for name, cls in PLANNERS.items():
        for f in option_fields(cls):
            assert spec_of(f) is not None, f"{name}.{f.name} declares no type and range"
            assert spec_of(f).problem(f.default) is None, f"{name}.{f.name}"


@pytest.mark.parametrize("text, planner, key", [
    ("nspmr:rays", "nspmr", "rays"),
    ("nspmr:retries=-1", "nspmr", "retries"),
    ("nspmr:retries=1.5", "nspmr", "retries"),
    ("fuzzy:revisits=1.5", "fuzzy", "revisits"),
    ("fuzzy:cell=inf", "fuzzy", "cell"),
    ("fuzzy:rays=1", "fuzzy", "rays"),
    ("fuzzy:rays=2", "fuzzy", "rays"),
    ("bug2:standoff=inf", "bug2", "standoff"),
    ("bug2:standoff=nan", "bug2", "standoff"),
    ("nspmr:rays=" + "1" + "0" * 30, "nspmr", "rays"),
    (f"bug2:rays={MAX_RAYS + 8}", "bug2", "rays"),
    ("pointbug:scan=up", "pointbug", "scan"),
    ("nspmr:rule_i=maybe", "nspmr", "rule_i"),
    ("nspmr:bogus=1", "nspmr", "bogus"),
    ("nspmr:retries=1:retries=2", "nspmr", "retries"),
])
def test_bad_values_name_the_planner_and_the_key(text, planner, key):
    with pytest.raises(OptionError) as e:
        PlannerConfig.parse(text)
    assert isinstance(e.value, InputError) and isinstance(e.value, ValueError)
    assert str(e.value).startswith(f"{planner}: {key}: "), str(e.value)


@pytest.mark.parametrize("text", ["nspmr::", ":", "", "nspmr:=3", "dijkstra"])
def test_bad_syntax_is_an_option_error(text):
    with pytest.raises(OptionError):
        PlannerConfig.parse(text)


def test_the_planner_own_checks_are_option_errors_too():
    with pytest.raises(OptionError, match="^nspmr: .*8 lattice rays"):
        PlannerConfig.parse("nspmr:rays=16").build(step=0.2)
    with pytest.raises(OptionError, match="^fuzzy: rays: "):
        make_planner("fuzzy", rays=2)
    with pytest.raises(OptionError, match="^bug2: standoff: "):
        nspmr.Planner.__init__  # noqa: B018 - the class itself checks, too
        PLANNERS["bug2"](standoff=float("inf"))


@pytest.mark.parametrize("argv, needle", [
    (["run", "paper-1", "-p", "nspmr:rays"], "nspmr: rays: expected KEY=VALUE"),
    (["run", "paper-1", "-p", "nspmr::"], "nspmr: an empty option"),
    (["run", "paper-1", "-p", "nspmr", "-o", "retries=-1"], "nspmr: retries: "),
    (["run", "paper-1", "-p", "nspmr", "-o", "retries=1.5"], "nspmr: retries: "),
    (["run", "paper-1", "-p", "fuzzy", "-o", "revisits=1.5"], "fuzzy: revisits: "),
    (["run", "paper-1", "-p", "fuzzy", "-o", "cell=inf"], "fuzzy: cell: "),
    (["run", "paper-1", "-p", "fuzzy", "-o", "rays=2"], "fuzzy: rays: "),
    (["run", "paper-1", "-p", "bug2", "-o", "standoff=inf"], "bug2: standoff: "),
    (["run", "paper-1", "-p", "bug2", "-o", "rays=" + "1" + "0" * 30], "bug2: rays: "),
    (["compare", "paper-1", "-p", "nspmr,fuzzy:rays=1"], "fuzzy: rays: "),
    (["bench", "--scenario", "paper-1", "-p", "fuzzy:revisits=1.5", "--db", "x.sqlite"],
     "fuzzy: revisits: "),
    (["bench", "--scenario", "paper-1", "-p", "bug2", "-o", "bug2.standoff=inf", "--db",
      "x.sqlite"], "bug2: standoff: "),
])
def test_cli_refuses_bad_configs_with_one_line(argv, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err
    assert "sensor range" not in err[0]
    assert not (tmp_path / "x.sqlite").exists()


def test_the_api_takes_a_config_text_or_object():
    a = nspmr.simulate("paper-1", "nspmr:rule_ii=true")
    b = nspmr.simulate("paper-1", PlannerConfig.parse("nspmr"))
    c = nspmr.simulate("paper-1", "nspmr")
    assert a.status == b.status == c.status and a.steps == b.steps == c.steps
    assert a.path_length == c.path_length
    with pytest.raises(OptionError, match="retries"):
        nspmr.simulate("paper-1", "nspmr:retries=-1")


def test_config_pickles_and_hashes():
    import pickle

    c = PlannerConfig.parse("bug2:standoff=0.25:turn=right")
    assert pickle.loads(pickle.dumps(c)) == c and len({c, PlannerConfig.parse(c.label())}) == 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.name = "bug1"


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("nspmrbug2fzy:=,.-_01e9 infaoxlt")), max_size=40))
def test_any_text_is_a_config_or_an_option_error(text):
    try:
        c = PlannerConfig.parse(text)
    except OptionError:
        return
    assert PlannerConfig.parse(c.label()) == c
