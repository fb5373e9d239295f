"""The pedtrack-mot executable (cpp/src/apps/pedtrack_mot.cpp), checked against the Python side:
the same run writes the same bytes as ``pedtrack track``, and the defaults and names it shows
are those of the bound C++ structs.

The executable is $PEDTRACK_MOT_EXE (scripts/test.sh exports its build) or ``pedtrack-mot`` on
PATH (the wheel installs it next to the ``pedtrack`` script)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import pedtrack_cpp as pt
from pedtrack_cpp import cli

from _config_walk import leaves  # noqa: E402

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = None


def _find_exe() -> str | None:
    env = os.environ.get("PEDTRACK_MOT_EXE")
    if env and Path(env).is_file():
        return env
    return shutil.which("pedtrack-mot")


EXE = _find_exe()
pytestmark = pytest.mark.skipif(
    EXE is None,
    reason="pedtrack-mot not found: set PEDTRACK_MOT_EXE (scripts/test.sh does) or put it on "
    "PATH (needs CLI11 at build time: libcli11-dev)",
)


def run(*args: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, check=False)


def one_line(text: str) -> str:
    lines = text.splitlines()
    assert len(lines) == 1, text
    return lines[0]


def as_text(value: Any) -> str:
    """How a field's value is written on the command line."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if hasattr(type(value), "__members__"):
        return value.name
    return str(value)


def same_value(text: str, value: Any) -> bool:
    if isinstance(value, bool) or hasattr(type(value), "__members__"):
        return text == as_text(value)
    if isinstance(value, int):
        return int(text) == value
    return float(text) == value  # exact: the executable prints shortest round-trip text


# ---- same bytes as Python ---------------------------------------------------------------------


@pytest.mark.data
@pytest.mark.parametrize("tracker", ["jipda", "gnn"])
@pytest.mark.parametrize("sequence", ["TUD-Campus", "KITTI-17"])
def test_the_executable_writes_the_bytes_pedtrack_track_writes(
    data: Path, tmp_path: Path, tracker: str, sequence: str, capsys: pytest.CaptureFixture[str]
) -> None:
    seq_dir = data / "MOT15/train" / sequence
    exe_out = tmp_path / "exe" / f"{sequence}.txt"
    done = run(seq_dir, "--tracker", tracker, "-o", exe_out)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"wrote {exe_out}: ")
    assert cli.main(["track", str(seq_dir), "--tracker", tracker,
                     "--out", str(tmp_path / "py")]) == 0  # fmt: skip
    capsys.readouterr()
    expected = (tmp_path / "py" / f"{sequence}.txt").read_bytes()
    assert len(expected) > 1000
    assert exe_out.read_bytes() == expected
    # a detection file with its seqinfo.ini two folders up is the same input
    by_file = tmp_path / "by_file.txt"
    assert run(seq_dir / "det" / "det.txt", "--tracker", tracker, "-o", by_file).returncode == 0
    assert by_file.read_bytes() == expected


@pytest.mark.data
def test_options_and_set_overrides_agree(
    data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    seq_dir = data / "MOT15/train/TUD-Campus"
    exe_out = tmp_path / "exe.txt"
    done = run(seq_dir, "--preset", "paper", "--score-threshold", "30", "--report.max-misses",
               "2", "--jipda.p-detect", "0.8", "--measurement.anchor", "foot", "-o", exe_out)
    assert done.returncode == 0, done.stderr
    argv = ["track", str(seq_dir), "--preset", "paper", "--score-threshold", "30", "--set",
            "report.max_misses=2", "--set", "jipda.p_detect=0.8", "--set",
            "measurement.anchor=foot", "--out", str(tmp_path / "py")]  # fmt: skip
    assert cli.main(argv) == 0
    capsys.readouterr()
    assert exe_out.read_bytes() == (tmp_path / "py" / "TUD-Campus.txt").read_bytes()
    default = tmp_path / "default.txt"
    assert run(seq_dir, "-o", default).returncode == 0
    assert default.read_bytes() != exe_out.read_bytes()


# ---- help, version, configuration ------------------------------------------------------------


def test_help_shows_every_field_with_the_default_of_the_cpp_struct() -> None:
    done = run("--help")
    assert done.returncode == 0 and done.stderr == ""
    shown = dict(re.findall(r"(?:^\s+|,)--([a-z_.-]+) \S+?=(\S+)", done.stdout, re.MULTILINE))
    expected = leaves(pt.TrackerConfig.image_plane())
    assert len(expected) > 30
    for key, value in expected.items():
        flag = key.replace("_", "-")
        assert flag in shown, f"--{flag} ({key}) is not in --help"
        assert same_value(shown[flag], value), (key, shown[flag], value)
    # the image preset differs from the paper's values where it should
    paper = pt.TrackerConfig()
    assert not same_value(shown["kinematic.sigma-q"], paper.kinematic.sigma_q)
    assert shown["measurement.anchor"] == "foot" and paper.measurement.anchor.name == "centre"


def test_version_is_the_package_version() -> None:
    done = run("--version")
    assert done.returncode == 0
    assert done.stdout.strip() == f"pedtrack-mot {pt.__version__}"


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
@pytest.mark.parametrize(("preset", "config"), [("image", pt.TrackerConfig.image_plane()),
                                                ("paper", pt.TrackerConfig())])  # fmt: skip
def test_print_config_is_toml_of_the_preset(preset: str, config: Any) -> None:
    done = run("--preset", preset, "--print-config")
    assert done.returncode == 0, done.stderr
    printed = tomllib.loads(done.stdout)
    flat = {k: v for k, v in printed.items() if not isinstance(v, dict)}
    for section, values in printed.items():
        if isinstance(values, dict):
            flat.update({f"{section}.{k}": v for k, v in values.items()})
    expected = leaves(config)
    assert set(flat) == set(expected)
    for key, value in expected.items():
        assert same_value(as_text(flat[key]), value), (key, flat[key], value)


def test_config_file_round_trip(tmp_path: Path) -> None:
    done = run("--preset", "paper", "--tracker", "gnn", "--jipda.p-detect", "0.8",
               "--gnn.memory", "gallery", "--report.only-confirmed", "false", "--print-config")
    assert done.returncode == 0, done.stderr
    assert 'method = "gnn"' in done.stdout and "p_detect = 0.8" in done.stdout
    saved = tmp_path / "pedtrack.toml"
    saved.write_text(done.stdout)
    again = run("--config", saved, "--print-config")
    assert again.returncode == 0, again.stderr
    assert again.stdout == done.stdout
    # the command line overrides the file
    override = run("--config", saved, "--jipda.p-detect", "0.7", "--print-config")
    assert override.stdout == done.stdout.replace("p_detect = 0.8", "p_detect = 0.7")


def test_config_file_ini_with_dotted_keys(tmp_path: Path) -> None:
    ini = tmp_path / "pedtrack.ini"
    ini.write_text("; INI with dotted keys and a section\ntracker = gnn\nscore_threshold = 3\n"
                   "jipda.p-detect = 0.5\n[existence]\nw_init = 0.6\n")  # fmt: skip
    done = run("--config", ini, "--print-config")
    assert done.returncode == 0, done.stderr
    for line in ('method = "gnn"', "score_threshold = 3", "p_detect = 0.5", "w_init = 0.6"):
        assert line in done.stdout.splitlines()


# ---- errors -----------------------------------------------------------------------------------


@pytest.mark.data
def test_a_malformed_detection_row_exits_2_naming_file_and_line(
    data: Path, tmp_path: Path
) -> None:
    source = data / "MOT15/train/TUD-Campus"
    seq = tmp_path / "TUD-Campus"
    (seq / "det").mkdir(parents=True)
    shutil.copy(source / "seqinfo.ini", seq / "seqinfo.ini")
    lines = (source / "det" / "det.txt").read_text().splitlines()
    (seq / "det" / "det.txt").write_text("\n".join(lines) + "\n")
    out = tmp_path / "out.txt"
    assert run(seq, "-o", out).returncode == 0
    before = out.read_bytes()
    fields = lines[9].split(",")
    fields[4] = "wide"
    lines[9] = ",".join(fields)
    det = seq / "det" / "det.txt"
    det.write_text("\n".join(lines) + "\n")
    done = run(seq, "-o", out)
    assert done.returncode == 2 and done.stdout == ""
    assert one_line(done.stderr) == (
        f"pedtrack-mot: error: {det}:10: field 5 (width) must be a finite number >= 0, got 'wide'"
    )
    assert out.read_bytes() == before  # the earlier result is intact


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--bogus"], "The following argument was not expected: --bogus"),
        (["--tracker", "sort", "x"], "--tracker: must be one of jipda, gnn, got 'sort'"),
        (["--jipda.p-detect", "1.5", "--print-config"], "p_detect must be in (0, 1], got 1.5"),
        (["--jipda.p-detect", "high", "--print-config"], "--jipda.p-detect"),
        (["--jipda.max-exact-nodes", "-1", "--print-config"], "must be >= 0, got '-1'"),
        ([], "INPUT is required"),
        (["no/such/sequence", "-o", "x.txt"], "input 'no/such/sequence' does not exist"),
    ],
)
def test_usage_and_input_errors_exit_2_with_one_line(args: list[str], message: str) -> None:
    done = run(*args)
    assert done.returncode == 2
    line = one_line(done.stderr)
    assert line.startswith("pedtrack-mot: error: ") and message in line, line


def test_unknown_config_keys_are_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[jipda]\np_detcet = 0.8\n")
    done = run("--config", bad, "--print-config")
    assert done.returncode == 2
    assert "jipda.p-detcet" in one_line(done.stderr)


def test_a_missing_seqinfo_is_named(tmp_path: Path) -> None:
    det = tmp_path / "det.txt"
    det.write_text("1,-1,10,10,20,40,1\n")
    done = run(det, "-o", tmp_path / "out.txt")
    assert done.returncode == 2
    assert "no seqinfo.ini at" in one_line(done.stderr) and "--seqinfo" in done.stderr
    seqinfo = tmp_path / "seqinfo.ini"
    seqinfo.write_text("[Sequence]\nname=S\nimDir=img1\nframeRate=10\nseqLength=2\n"
                       "imWidth=640\nimHeight=480\nimExt=.jpg\n")  # fmt: skip
    done = run(det, "--seqinfo", seqinfo, "-o", tmp_path / "out.txt")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "out.txt").is_file()


def _tiny_sequence(root: Path) -> Path:
    """<root>/S with seqinfo.ini (2 frames) and det/det.txt."""
    seq = root / "S"
    (seq / "det").mkdir(parents=True)
    (seq / "seqinfo.ini").write_text("[Sequence]\nname=S\nimDir=img1\nframeRate=10\n"
                                     "seqLength=2\nimWidth=640\nimHeight=480\nimExt=.jpg\n")
    (seq / "det" / "det.txt").write_text("1,-1,10,10,20,40,1\n2,-1,11,10,20,40,1\n")
    return seq


@pytest.mark.parametrize("which", ["det", "seqinfo", "config", "camera-motion", "hard link"])
def test_an_output_that_is_an_input_exits_2_and_keeps_the_input(
    tmp_path: Path, which: str
) -> None:
    seq = _tiny_sequence(tmp_path)
    det, seqinfo = seq / "det" / "det.txt", seq / "seqinfo.ini"
    config = tmp_path / "c.toml"
    config.write_text("[jipda]\np_detect = 0.8\n")
    motion = tmp_path / "motion.txt"
    motion.write_text("frame,a11,a12,tx,a21,a22,ty\n")
    extra: list[Any] = ["--config", config, "--camera-motion", motion]
    target, what = {
        "det": (det, "detection file"),
        "seqinfo": (seqinfo, "seqinfo.ini"),
        "config": (config, "--config file"),
        "camera-motion": (motion, "--camera-motion file"),
        "hard link": (det, "detection file"),
    }[which]
    output: Path = target
    if which == "hard link":
        output = tmp_path / "link.txt"
        os.link(det, output)
    else:  # the same file by another spelling
        output = Path(os.path.relpath(target, Path.cwd()))
    before = {p: p.read_bytes() for p in (det, seqinfo, config, motion)}
    done = run(seq, "-o", output, *extra)
    assert done.returncode == 2 and done.stdout == ""
    assert one_line(done.stderr) == (
        f"pedtrack-mot: error: output '{output}' is the same file as the {what} "
        f"'{det if which == 'hard link' else target}'; refusing to overwrite an input"
    )
    assert {p: p.read_bytes() for p in before} == before


@pytest.mark.parametrize("kind", ["fifo", "symlink", "directory"])
def test_an_output_that_is_no_regular_file_exits_2_and_stays(tmp_path: Path, kind: str) -> None:
    # Only files under tmp_path: a writer without the check would replace the target.
    seq = _tiny_sequence(tmp_path)
    output = tmp_path / "out.txt"
    if kind == "fifo":
        os.mkfifo(output)
        name = "a FIFO"
    elif kind == "symlink":
        (tmp_path / "real.txt").write_text("kept\n")
        output.symlink_to(tmp_path / "real.txt")
        name = "a symbolic link"
    else:
        (output / "inside").mkdir(parents=True)
        name = "a directory"
    done = run(seq, "-o", output)
    assert done.returncode == 2, done.stderr
    assert one_line(done.stderr) == (
        f"pedtrack-mot: error: cannot write '{output}': it is {name}, not a regular file"
    )
    if kind == "fifo":
        assert output.is_fifo()
    elif kind == "symlink":
        assert output.is_symlink() and (tmp_path / "real.txt").read_text() == "kept\n"
    else:
        assert (output / "inside").is_dir()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["S", "out.txt", *(["real.txt"] if kind == "symlink" else [])]
    )  # no temporary file left


def test_a_huge_box_and_a_json_file_name_file_and_line(tmp_path: Path) -> None:
    seq = _tiny_sequence(tmp_path)
    det = seq / "det" / "det.txt"
    det.write_text("1,-1,10,10,20,1e300,1\n")
    done = run(seq, "-o", tmp_path / "out.txt")
    assert done.returncode == 2
    assert one_line(done.stderr) == (
        f"pedtrack-mot: error: {det}:1: box corners must be within +-1e+09 px "
        "(kMaxBoxCoordinate), got left 10, top 10, width 20, height 1e+300"
    )
    det.write_text('{"frame": 1}\n')
    done = run(seq, "-o", tmp_path / "out.txt")
    assert done.returncode == 2
    assert one_line(done.stderr) == (
        f"pedtrack-mot: error: {det}:1: line 1 is not a header and not a detection row: "
        "'{\"frame\": 1}'"
    )
    assert not (tmp_path / "out.txt").exists()
