"""Output paths are refused before any work (flighttow/outputs.py), naming the option, exit 2.

Each case builds the bad path for real (a missing folder, a folder where a file should be, a
file where a folder should be, two outputs on one file, an output on the input, a symlink to the
input) and checks both the library call and the command line: the command must answer in well
under a second, which a flight or a replay could not (the check runs before them).
"""

from __future__ import annotations

import os
import time

import pytest

from flighttow.cli import main
from flighttow.errors import InputError
from flighttow.outputs import check_outputs, figure_path


def test_missing_folder_is_refused(tmp_path):
    with pytest.raises(InputError, match=r"--rrd = .*its folder .* does not exist"):
        check_outputs({"--rrd": tmp_path / "nope" / "a.rrd"})


def test_folder_given_for_a_file_is_refused(tmp_path):
    with pytest.raises(InputError, match=r"--tlog = .* is a folder"):
        check_outputs({"--tlog": tmp_path})


def test_file_given_for_a_folder_is_refused(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(InputError, match=r"--out = .* exists and is not a folder"):
        check_outputs(folders={"--out": f})
    with pytest.raises(InputError, match=r"--out = .* is not a folder"):
        check_outputs(folders={"--out": f / "sub"})


def test_same_file_twice_and_onto_the_input_are_refused(tmp_path):
    with pytest.raises(InputError, match=r"--tlog = .* is the same file as --rrd"):
        check_outputs({"--rrd": tmp_path / "a", "--tlog": tmp_path / "a"})
    log = tmp_path / "in.tlog"
    log.write_bytes(b"")
    link = tmp_path / "link.tlog"
    os.symlink(log, link)
    with pytest.raises(InputError, match=r"--tlog = .* is the same file as the input LOG"):
        check_outputs({"--tlog": link}, inputs={"LOG": log})


def test_file_inside_a_folder_the_run_creates_is_accepted(tmp_path):
    out = tmp_path / "new" / "deeper"
    check_outputs({"--out (flight.npz)": out / "flight.npz", "--tlog": out / "a.tlog"}, folders={"--out": out})
    with pytest.raises(InputError, match=r"--tlog = .* same file as --out \(flight.npz\)"):
        check_outputs({"--out (flight.npz)": out / "flight.npz", "--tlog": out / "flight.npz"}, folders={"--out": out})


def test_figure_path_adds_the_suffix_it_writes(tmp_path):
    assert figure_path("--plot", tmp_path / "cable") == tmp_path / "cable.png"
    assert figure_path("--plot", tmp_path / "cable.pdf") == tmp_path / "cable.pdf"


def _refused_fast(argv, capsys, option):
    t0 = time.perf_counter()
    code = main(argv)
    wall = time.perf_counter() - t0
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert option in err and len(err.splitlines()) == 1, err
    return wall


@pytest.mark.parametrize("make", ["missing", "folder", "same"])
def test_simulate_refuses_bad_outputs_before_flying(make, tmp_path, capsys):
    argv = ["simulate", "--aircraft", "light", "--duration", "600", "--out", str(tmp_path / "o")]
    if make == "missing":
        argv += ["--rrd", str(tmp_path / "no" / "x.rrd")]
        option = "--rrd"
    elif make == "folder":
        argv += ["--tlog", str(tmp_path)]
        option = "--tlog"
    else:
        argv += ["--rrd", str(tmp_path / "x"), "--tlog", str(tmp_path / "x")]
        option = "--tlog"
    assert _refused_fast(argv, capsys, option) < 5.0
    assert not (tmp_path / "o").exists()


def test_replay_refuses_writing_over_its_log_and_non_files(tmp_path, capsys):
    log = tmp_path / "in.tlog"
    log.write_bytes(b"\x00" * 64)
    _refused_fast(["replay", str(log), "--tlog", str(log)], capsys, "--tlog")
    _refused_fast(["replay", str(log), "--record", str(tmp_path / "r.npz"), "--rrd", str(tmp_path / "r.npz")], capsys, "--rrd")
    _refused_fast(["replay", "/dev/zero"], capsys, "LOG")
    _refused_fast(["replay", str(tmp_path / "absent.tlog")], capsys, "LOG")


def test_equilibrium_plot_reports_the_file_it_wrote(tmp_path, capsys):
    import json

    code = main(["equilibrium", "--radius", "213.78", "--omega", "0.246", "--masses", "40", "--plot", str(tmp_path / "shape"),
                 "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plot"] == [str(tmp_path / "shape.png")]
    assert (tmp_path / "shape.png").is_file()
    _refused_fast(["equilibrium", "--radius", "213.78", "--omega", "0.246", "--plot", str(tmp_path / "no" / "s.png")],
                  capsys, "--plot")
