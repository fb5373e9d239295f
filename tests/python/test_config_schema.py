"""TrackerConfig.set / get, config_keys() and the presets, all from the C++ schema
(pedtrack/config_schema.hpp), checked against the bound structs' own attributes; and --set on
``pedtrack track`` and pedtrack-mot."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

import pedtrack_cpp as pt
from pedtrack_cpp import cli

from _config_walk import leaves  # noqa: E402


def attr(config: Any, key: str) -> Any:
    *path, leaf = key.split(".")
    for part in path:
        config = getattr(config, part)
    return getattr(config, leaf)


def other_value(value: Any) -> Any:
    """A value of the same type that differs from `value`."""
    if isinstance(value, bool):
        return not value
    if hasattr(type(value), "__members__"):
        return next(m for m in type(value).__members__.values() if m != value)
    if isinstance(value, int):
        return value + 3
    return value * 0.5 + 0.1234567


def test_config_keys_are_the_fields_of_the_structs() -> None:
    keys = pt.config_keys()
    assert keys == list(leaves(pt.TrackerConfig()))
    assert len(keys) == 67 and keys[0] == "method" and "jipda.p_detect" in keys


@pytest.mark.parametrize("key", pt.config_keys())
def test_get_and_set_agree_with_the_attributes(key: str) -> None:
    config = pt.TrackerConfig.mot15_frcnn()  # finite values everywhere (image_plane: -inf)
    assert config.get(key) == attr(config, key)
    assert type(config.get(key)) is type(attr(config, key))
    new = other_value(config.get(key))
    before = leaves(config)
    config.set(key, new)
    after = leaves(config)
    assert attr(config, key) == new
    assert {k for k in after if after[k] != before[k]} == {key}  # exactly that field changed
    # the text form sets the same value
    again = pt.TrackerConfig.mot15_frcnn()
    text = new.name if hasattr(type(new), "__members__") else (
        ("true" if new else "false") if isinstance(new, bool) else repr(new))
    again.set(key, text)
    assert attr(again, key) == new


def test_floats_are_set_exactly() -> None:
    config = pt.TrackerConfig()
    for value in (0.1, 1 / 3, 0.141 / 1.7, 1e-300, 5e-324, 1.7976931348623157e308):
        config.set("kinematic.sigma_q", value)
        assert config.kinematic.sigma_q == value
    config.set("detection.score_threshold", math.inf)
    assert config.detection.score_threshold == math.inf
    with pytest.raises(ValueError, match=r"^detection\.score_threshold must be a number below \+inf \(-inf keeps every detection\), got inf$"):
        config.validate()
    config.set("surveillance_area", 12)  # an int for a float field
    assert config.surveillance_area == 12.0


def test_enum_fields_take_members_and_names() -> None:
    config = pt.TrackerConfig()
    config.set("method", pt.Method.gnn)
    config.set("measurement.anchor", "foot")
    assert config.method == pt.Method.gnn and config.measurement.anchor == pt.Anchor.foot
    assert config.get("gnn.memory") == pt.EmbeddingMemory.moving_average


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("jipda.p_detec", "0.8", r"^unknown configuration key 'jipda\.p_detec'; did you mean "
                                 r"'jipda\.p_detect'\?$"),
        ("colour", "red",
         r"^unknown configuration key 'colour'; see pedtrack_cpp\.config_keys\(\) or "
         r"pedtrack-mot --print-config for the \d+ keys$"),
        ("p_detect", "0.8",
         r"^unknown configuration key 'p_detect'; did you mean 'jipda\.p_detect'\?$"),
        ("p_gate", "0.8", r"^unknown configuration key 'p_gate'; did you mean 'jipda\.p_gate' "
                          r"or 'gnn\.p_gate'\?$"),
        ("gnn", "1", r"^'gnn' is a group of settings; set one of its fields, e\.g\. "
                     r"gnn\.appearance_weight$"),
        ("jipda.p_detect", "abc", r"^jipda\.p_detect must be a number, got 'abc'$"),
        ("gnn.max_misses", "2.5", r"^gnn\.max_misses must be an integer, got '2\.5'$"),
        ("gnn.max_misses", 2.5, r"^gnn\.max_misses must be an integer, got '2\.5'$"),
        ("jipda.max_exact_nodes", -1, r"^jipda\.max_exact_nodes must be >= 0, got '-1'$"),
        ("report.only_confirmed", "yes",
         r"^report\.only_confirmed must be true or false, got 'yes'$"),
        ("measurement.noise_scale", "metres",
         r"^NoiseScale must be one of 'fixed', 'box_height', got 'metres' "
         r"\(measurement\.noise_scale\)$"),
    ],
)
def test_bad_keys_and_values_raise_naming_them(key: str, value: Any, message: str) -> None:
    config = pt.TrackerConfig()
    with pytest.raises(ValueError, match=message):
        config.set(key, value)
    assert leaves(config) == leaves(pt.TrackerConfig())


def test_get_of_an_unknown_key_and_a_value_of_another_type() -> None:
    with pytest.raises(ValueError, match=r"^unknown configuration key 'nope'; see "):
        pt.TrackerConfig().get("nope")
    with pytest.raises(TypeError, match=r"must be a str, bool, int or float, got list"):
        pt.TrackerConfig().set("jipda.p_detect", [0.8])


def test_set_does_not_validate_until_asked() -> None:
    config = pt.TrackerConfig()
    config.set("existence.w_delete", 0.9)
    with pytest.raises(ValueError, match="w_delete must be below w_confirm"):
        config.validate()
    config.set("existence.w_confirm", 0.95)
    config.validate()


def test_presets_come_from_one_table() -> None:
    assert pt.preset_names() == ["image", "mot15-frcnn", "mot15-acf", "paper", "ground"] == list(pt.presets())
    assert leaves(pt.preset_config("image")) == leaves(pt.TrackerConfig.image_plane())
    assert leaves(pt.preset_config("mot15-acf")) == leaves(pt.TrackerConfig.mot15_acf())
    assert leaves(pt.preset_config("paper")) == leaves(pt.TrackerConfig())
    with pytest.raises(ValueError,
                       match=r"^preset must be one of 'image', 'mot15-frcnn', 'mot15-acf', 'paper', 'ground', got 'x'$"):
        pt.preset_config("x")


def test_occlusion_section_is_on_in_the_ground_preset_only() -> None:
    assert pt.preset_config("ground").occlusion.enabled is True
    assert pt.preset_config("ground").occlusion.static_map is True
    for name in ("image", "mot15-frcnn", "mot15-acf", "paper"):
        assert pt.preset_config(name).occlusion.enabled is False, name
        assert pt.preset_config(name).occlusion.static_map is False, name
    config = pt.TrackerConfig()
    config.set("occlusion.enabled", "true")
    config.set("occlusion.full_visibility", 0.75)
    assert isinstance(config.occlusion, pt.OcclusionConfig)
    assert config.occlusion.enabled is True and config.occlusion.full_visibility == 0.75
    config.validate()
    config.set("occlusion.full_visibility", 1.5)
    with pytest.raises(ValueError,
                       match=r"^occlusion.full_visibility must be in \(0, 1\], got 1.5$"):
        config.validate()
    config.set("occlusion.full_visibility", 1.0)
    config.set("occlusion.map_floor", 0.0)
    with pytest.raises(ValueError, match=r"^occlusion.map_floor must be in \(0, 1\], got 0$"):
        config.validate()


def test_docs_come_from_the_schema() -> None:
    assert "P_D" in pt.JipdaConfig.p_detect.__doc__
    assert pt.AppearanceConfig.max_kappa == 200.0
    assert [m for m in pt.NoiseScale.__members__] == ["fixed", "box_height"]
    assert "JipdaConfig" in pt.TrackerConfig.jipda.__doc__


# ---- --set on the command lines ---------------------------------------------------------------


def test_pedtrack_track_set_errors_are_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "results"
    for item, message in [
        ("jipda.p_detect", "--set expects KEY=VALUE, got 'jipda.p_detect'"),
        ("jipda.p_detec=0.8", "unknown configuration key 'jipda.p_detec'; did you mean "
                              "'jipda.p_detect'?"),
        ("p_detect=0.8", "unknown configuration key 'p_detect'; did you mean 'jipda.p_detect'?"),
        ("jipda.p_detect=1.5", "jipda.p_detect must be in (0, 1], got 1.5"),
        ("gnn.memory=lru", "EmbeddingMemory must be one of 'moving_average', 'gallery', got "
                           "'lru' (gnn.memory)"),
        ("existence.w_delete=0.9", "existence.w_delete must be below w_confirm"),
    ]:
        assert cli.main(["track", str(tmp_path), "--out", str(out), "--set", item]) == 2
        err = capsys.readouterr().err
        assert len(err.splitlines()) == 1, err
        assert err.startswith(f"pedtrack track: error: {message}"), err
    assert not out.exists()


def _exe() -> str | None:
    env = os.environ.get("PEDTRACK_MOT_EXE")
    return env if env and Path(env).is_file() else shutil.which("pedtrack-mot")


EXE = _exe()
needs_exe = pytest.mark.skipif(EXE is None, reason="pedtrack-mot not found (PEDTRACK_MOT_EXE)")


def _run(*args: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, check=False)


@needs_exe
def test_pedtrack_mot_set_applies_after_options_and_config_file(tmp_path: Path) -> None:
    toml = tmp_path / "c.toml"
    toml.write_text("[jipda]\np_detect = 0.6\n")
    done = _run("--config", toml, "--jipda.p-detect", "0.7", "--set", "jipda.p_detect=0.8",
                "--set", "method=gnn", "--set", "gnn.memory=gallery", "--print-config")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert 'method = "gnn"' in lines and "p_detect = 0.8" in lines and 'memory = "gallery"' in lines
    # --print-config is to_toml of the same config the bindings build
    config = pt.TrackerConfig.image_plane()
    for item in ("jipda.p_detect=0.8", "method=gnn", "gnn.memory=gallery"):
        cli.apply_override(config, item)
    printed = dict(re.findall(r"^(\w+) = (.+)$", done.stdout, re.MULTILINE))
    assert printed["p_detect"] == repr(config.jipda.p_detect)


@needs_exe
@pytest.mark.parametrize(
    ("item", "message"),
    [
        ("jipda.p_detect", "--set expects KEY=VALUE, got 'jipda.p_detect'"),
        ("jipda.p_detec=1", "unknown configuration key 'jipda.p_detec'; did you mean "
                            "'jipda.p_detect'?"),
        ("p_detect=1", "unknown configuration key 'p_detect'; did you mean 'jipda.p_detect'?"),
        ("gnn.max_misses=x", "gnn.max_misses must be an integer, got 'x'"),
        ("jipda.p_detect=1.5", "jipda.p_detect must be in (0, 1], got 1.5"),
    ],
)
def test_pedtrack_mot_set_errors_exit_2_with_one_line(item: str, message: str) -> None:
    done = _run("--set", item, "--print-config")
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"pedtrack-mot: error: {message}"), lines


@needs_exe
def test_pedtrack_mot_help_lists_the_schema_help_and_presets() -> None:
    done = _run("--help")
    assert done.returncode == 0
    text = " ".join(done.stdout.split())
    assert "P_D: probability that an existing target is detected" in text
    assert "--preset image|mot15-frcnn|mot15-acf|paper|ground=image" in text
    assert "--set KEY=VALUE" in text
    for name, description in pt.presets().items():
        assert f"{name}: {' '.join(description.split())}" in text


@needs_exe
def test_pedtrack_mot_takes_both_spellings_of_an_option_and_of_a_set_key() -> None:
    for args in (["--jipda.p-detect", "0.7"], ["--jipda.p_detect", "0.7"],
                 ["--jipda.p_detect=0.7"], ["--set", "jipda.p-detect=0.7"],
                 ["--report.max_misses", "1", "--jipda.p_detect", "0.7"]):
        done = _run(*args, "--print-config")
        assert done.returncode == 0, (args, done.stderr)
        assert "p_detect = 0.7" in done.stdout.splitlines(), args
    # values are not options: a --set item keeps its underscores in the value
    done = _run("--set", "measurement.anchor=foot", "--print-config")
    assert done.returncode == 0 and 'anchor = "foot"' in done.stdout.splitlines()
