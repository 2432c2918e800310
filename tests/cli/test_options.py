"""Typer options built from config dataclasses (bidemosyn.cli.options): the dataclass is the
one source of each option's name, type, default and help."""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import pytest
import typer
from typer.testing import CliRunner

from bidemosyn.cli import app
from bidemosyn.cli.common import handle_errors
from bidemosyn.cli.options import FIELDS, config_options, field_options
from bidemosyn.dataset.writer import WriterConfig
from bidemosyn.errors import InputError
from bidemosyn.policy.config import PolicyConfig, TrainConfig
from bidemosyn.synthesize.config import SynthesisConfig

runner = CliRunner()


@dataclass(frozen=True)
class Toy:
    steps: int = field(default=7, metadata={"help": "Steps to take."})
    scale: float = field(default=0.25, metadata={"help": "Scale factor."})
    name: str = field(default="toy", metadata={"help": "Its name."})
    fast: bool = field(default=False, metadata={"help": "Go fast."})
    checked: bool = field(default=True, metadata={"help": "Check it."})
    tags: tuple[str, ...] = field(default=("a", "b"), metadata={"help": "Tags."})
    label: Optional[str] = field(default=None, metadata={"help": "A label."})
    budget: int = field(default=3, metadata={"help": "Budget."})

    def __post_init__(self) -> None:
        if self.steps < 0:
            raise InputError(f"must be >= 0, got {self.steps}", field="steps")


def _toy_app(seen: dict) -> typer.Typer:
    toy = typer.Typer()

    @toy.command()
    @handle_errors
    @config_options(Toy, "toy_fields", flags={"name": "--title"}, unset={"budget": "the planner's"})
    def run(out: Path = typer.Option(..., "--out"), toy_fields: dict[str, Any] = FIELDS,
            verbose: bool = typer.Option(False, "--verbose")) -> None:
        seen["config"] = Toy(**{k: v for k, v in toy_fields.items() if v is not None})
        seen["raw"], seen["out"], seen["verbose"] = toy_fields, out, verbose

    @toy.callback()
    def main() -> None:  # keep `run` a sub-command
        pass

    return toy


def _help(args: list[str], target: typer.Typer = app) -> str:
    res = runner.invoke(target, [*args, "--help"], env={"COLUMNS": "250", "TERMINAL_WIDTH": "250"})
    assert res.exit_code == 0, res.output
    return re.sub(r"\s+", " ", res.output.replace("│", " "))


def test_defaults_and_help_come_from_the_dataclass():
    text = _help(["run"], _toy_app({}))
    assert "--steps <int> Steps to take. [default: 7]" in text
    assert "--scale <float> Scale factor. [default: 0.25]" in text
    assert "--title <str> Its name. [default: toy]" in text and "--name" not in text
    assert "--fast <bool> Go fast." in text and "--no-fast" not in text
    assert "--checked --no-checked" in text and "[default: checked]" in text
    assert "Tags (comma-separated). [default: a,b]" in text
    assert "Budget (default: the planner's)." in text
    assert "--out" in text and "--verbose" in text  # the command's own options stay


def test_the_defaults_reach_the_config_unchanged():
    seen: dict = {}
    res = runner.invoke(_toy_app(seen), ["run", "--out", "x"])
    assert res.exit_code == 0, res.output
    assert seen["config"] == Toy() and seen["raw"]["budget"] is None and seen["out"] == Path("x")


def test_values_on_the_command_line_reach_the_config():
    seen: dict = {}
    res = runner.invoke(_toy_app(seen), ["run", "--out", "x", "--steps", "3", "--scale", "2", "--title", "t",
                                         "--fast", "--no-checked", "--tags", "c, d,", "--label", "L",
                                         "--budget", "9", "--verbose"])
    assert res.exit_code == 0, res.output
    assert seen["config"] == Toy(steps=3, scale=2.0, name="t", fast=True, checked=False, tags=("c", "d"),
                                 label="L", budget=9)
    assert seen["verbose"] is True


@pytest.mark.parametrize("args", [["--steps", "three"], ["--scale", "big"], ["--name", "n"]])
def test_a_wrong_type_or_an_unknown_option_exits_2(args):
    seen: dict = {}
    res = runner.invoke(_toy_app(seen), ["run", "--out", "x", *args])
    assert res.exit_code == 2 and "config" not in seen


def test_the_dataclass_check_exits_2_through_handle_errors():
    res = runner.invoke(_toy_app({}), ["run", "--out", "x", "--steps", "-1"])
    assert res.exit_code == 2 and "steps" in res.output


def test_a_field_without_help_or_option_type_is_refused_when_the_cli_is_built():
    @dataclass
    class NoHelp:
        n: int = 1

    @dataclass
    class Nested:
        toy: Toy = field(default_factory=Toy, metadata={"help": "a nested config"})

    with pytest.raises(TypeError, match="no help"):
        field_options(NoHelp)
    with pytest.raises(TypeError, match="no command-line option"):
        field_options(Nested)
    with pytest.raises(TypeError, match="no field"):
        field_options(Toy, exclude=("nope",))
    with pytest.raises(TypeError, match="clashes"):
        config_options(Toy, "f")(lambda steps=1, f=FIELDS: None)


def _flags(cls, **select) -> dict[str, str]:
    return {o.field: o.flag.split("/")[0] for o in field_options(cls, **select)}


@pytest.mark.parametrize("cls", [TrainConfig, PolicyConfig])
def test_train_help_lists_every_config_field_with_its_default(cls):
    text = _help(["train"])
    unset = {"epochs", "batch_size", "points", "encoder_hidden"}  # the --schedule's
    for f in dataclasses.fields(cls):
        if f.name == "policy" and cls is TrainConfig:
            continue  # the nested PolicyConfig: its own fields are listed
        flag = "--" + f.name.replace("_", "-")
        m = re.search(" " + re.escape(flag) + r" <\w+> (.*?)(?= --[a-z-]+ <|$)", text)
        assert m, f"train --help lacks {flag}"
        assert f.metadata["help"].rstrip(".") in m.group(1)
        if f.name in unset:
            assert "(default: the schedule's" in m.group(1)
        elif not isinstance(f.default, bool):
            assert f"[default: {f.default}]" in m.group(1), (flag, m.group(1))


def test_train_keeps_its_flag_names():
    text = _help(["train"])
    for flag in ("--dataset", "--policy", "--out", "--epochs", "--device", "--seed", "--points", "--batch-size",
                 "--schedule", "--rho", "--frame", "--objects", "--rotations", "--extents", "--object-yaw",
                 "--anchors", "--clamp-invariants", "--threads", "--resume", "--stop-at", "--json"):
        assert f" {flag} " in text, flag


def test_synthesize_and_dataset_build_options_come_from_their_configs():
    text = _help(["synthesize"])
    assert _flags(SynthesisConfig, flags={"lam": "--lambda"}) == {
        "lam": "--lambda", "align": "--align", "points": "--points", "seed": "--seed", "segmenter": "--segmenter"}
    for flag in ("--lambda", "--no-align", "--points", "--seed", "--segmenter", "--formats", "--workers"):
        assert f" {flag} " in text, flag
    assert "[default: 1024]" in text and "[default: 1.0]" in text
    for args in (["synthesize"], ["dataset", "build"]):
        assert f"[default: {','.join(WriterConfig().formats)}]" in _help(args)
