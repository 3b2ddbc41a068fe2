"""make test and make test-fast: two pytest sessions that together run each selected test once."""

from pathlib import Path

import two_sessions

ROOT = Path(__file__).resolve().parents[1]


def test_the_lessons_and_the_rest_are_complements():
    (lessons, rest) = two_sessions.SESSIONS.values()
    assert lessons == ["-m", two_sessions.LESSONS]
    assert rest == ["-m", f"not ({two_sessions.LESSONS})"]


def test_the_fast_sessions_split_the_fast_tests_by_file():
    programs, library = two_sessions.FAST_SESSIONS.values()
    assert programs[:2] == library[:2] == ["-m", two_sessions.FAST]
    files = programs[2:]
    assert [arg.removeprefix("--ignore=") for arg in library[2:]] == files
    assert files and all((ROOT / path).is_file() for path in files)  # no --ignore of nothing


def test_a_failing_session_fails_the_run_and_an_empty_pair_selects_nothing(tmp_path, capsys):
    (tmp_path / "test_good.py").write_text("def test_ok():\n    assert True\n")
    (tmp_path / "test_bad.py").write_text("def test_no():\n    assert False\n")
    good, bad = str(tmp_path / "test_good.py"), str(tmp_path / "test_bad.py")
    quiet = ["-q", "-p", "no:cacheprovider"]
    logs = tmp_path / "logs"
    logs.mkdir()
    assert two_sessions.run_sessions(quiet, logs, {"a": [good], "b": [bad]}) == 1
    out = capsys.readouterr().out
    assert "make test: session b: FAILED (exit 1)" in out and "session a: passed" in out
    nothing = ["-k", "no_such_test"]
    assert two_sessions.run_sessions([*quiet, *nothing], logs, {"a": [good], "b": [good]}) == 5
