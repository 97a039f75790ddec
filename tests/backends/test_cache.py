"""The build cache under faults: damaged entries are rebuilt, killed builds leave whole entries or
none, and a cache that cannot be written falls back or stops with one line; the object cache below
it serves unchanged kernels to a changed build, and never a damaged object."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import ROOT, assert_whole_objects, random_arm

import rrpgen
from rrpgen.cache import MANIFEST
from rrpgen.cache import damage as _damage
from rrpgen.cli import main
from rrpgen.compiler import Options, build

RRP = ROOT / "examples" / "rrp.yaml"


def entry_of(cache: Path, name: str = "rrp") -> Path:
    (entry,) = [p for p in cache.iterdir() if p.is_dir() and p.name.startswith(f"{name}-")]
    return entry


def extension_of(entry: Path, name: str = "rrp") -> Path:
    (path,) = (entry / name).glob(f"_{name}.*.so")
    return path


DAMAGE = {
    "truncated extension": lambda e: extension_of(e).write_bytes(extension_of(e).read_bytes()[:1000]),
    "deleted extension": lambda e: extension_of(e).unlink(),
    "corrupted source": lambda e: (e / "rrp" / "rrp.c").write_bytes(b"X" + (e / "rrp" / "rrp.c").read_bytes()[1:]),
    "deleted wrapper": lambda e: (e / "rrp" / "__init__.py").unlink(),
    "deleted manifest": lambda e: (e / MANIFEST).unlink(),
    "garbled manifest": lambda e: (e / MANIFEST).write_text("{not json"),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(DAMAGE))
def test_a_damaged_entry_is_rebuilt_with_one_warning(case, tmp_path, monkeypatch, capsys):
    cache = tmp_path / "cache"
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(cache))
    assert not build(RRP).cached
    DAMAGE[case](entry_of(cache))
    out = tmp_path / "out"
    assert main(["build", str(RRP), "-o", str(out)]) == 0
    captured = capsys.readouterr()
    warnings = [line for line in captured.err.splitlines() if line.startswith("rrpgen: warning:")]
    assert len(warnings) == 1 and "is damaged" in warnings[0] and "rebuilt" in warnings[0], captured.err
    assert "served from the cache" not in captured.out
    assert _damage(entry_of(cache), "rrp") is None
    check = "import sys; sys.path.insert(0, sys.argv[1]); import rrp; print(rrp.M([0.1, 0.2, 0.3])[0, 0])"
    assert subprocess.run([sys.executable, "-c", check, str(out)], capture_output=True).returncode == 0
    assert main(["build", str(RRP), "-o", str(out)]) == 0
    assert "served from the cache" in capsys.readouterr().out


@pytest.mark.slow
def test_the_python_api_rebuilds_a_damaged_entry(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(cache))
    build(RRP)
    DAMAGE["truncated extension"](entry_of(cache))
    result = build(RRP)
    assert not result.cached and "is damaged" in result.cache_notes[0]


@pytest.mark.slow
def test_a_killed_build_never_leaves_a_broken_entry(tmp_path):
    """SIGKILL a build at several moments; every entry left is whole, and the next build works."""
    cache = tmp_path / "cache"
    spec = tmp_path / "arm.yaml"
    spec.write_text(random_arm(7, 4, "standard").replace("name: arm7", "name: killed"))
    env = dict(os.environ, RRPGEN_CACHE_DIR=str(cache))
    code = "import sys; from rrpgen.compiler import build; build(sys.argv[1])"
    for delay in (0.3, 0.9, 1.5, 2.2, 3.0):
        child = subprocess.Popen([sys.executable, "-c", code, str(spec)], env=env,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        child.send_signal(signal.SIGKILL)
        child.wait()
        for entry in (p for p in cache.glob("killed-*") if p.is_dir()):
            assert _damage(entry, "killed") is None, (delay, sorted(entry.rglob("*")))
        if any((cache / "objects").rglob("*.o")):
            assert_whole_objects(cache)
        if any(cache.glob("killed-*")):
            break  # the build finished before the kill: later kills would hit a cache hit
    done = subprocess.run([sys.executable, "-c", code + "; import rrpgen; print(rrpgen.build(sys.argv[1]).n)", str(spec)],
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "4", done.stderr
    leftovers = [p.name for p in cache.iterdir() if p.name.startswith(".killed-") and p.is_dir()]
    assert not leftovers, leftovers
    assert not [p for p in (cache / "objects").rglob(".*")], "a killed build's object left half-written"


@pytest.mark.slow
def test_a_cache_that_cannot_be_written_falls_back_with_a_warning(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(blocker / "cache"))
    out = tmp_path / "out"
    assert main(["build", str(RRP), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert err.count("rrpgen: warning:") == 1 and "cannot be written" in err and "built without caching" in err, err
    assert (out / "rrp" / "__init__.py").is_file()
    with pytest.warns(RuntimeWarning, match="built without caching"):
        assert rrpgen.build(RRP).n == 3


@pytest.mark.slow
def test_a_full_disk_stops_with_one_line(tmp_path):
    """Writes limited to 4 KiB (RLIMIT_FSIZE): the build stops with one error line, no traceback."""
    script = (
        "import resource, signal, sys\n"
        "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
        "resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))\n"
        "from rrpgen.cli import main\n"
        "sys.exit(main(['build', sys.argv[1], '-o', sys.argv[2]]))\n"
    )
    env = dict(os.environ, RRPGEN_CACHE_DIR=str(tmp_path / "cache"))
    done = subprocess.run([sys.executable, "-c", script, str(RRP), str(tmp_path / "out")], env=env,
                          capture_output=True, text=True, timeout=300)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 1 and len(lines) == 1 and lines[0].startswith("rrpgen: error:"), done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.slow
def test_adding_kernels_compiles_only_them(tmp_path, monkeypatch):
    """M, C, g ... and their fast path come from the object cache when --regressor adds its
    kernels; only the new kernels' units (their fast path included) and cffi's wrapper (which lists
    every kernel) are compiled."""
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(tmp_path / "cache"))
    compiled, units = build(RRP).units
    assert compiled == units
    more = build(RRP, Options(regressor=True))
    assert more.units[1] > units and more.units[0] == more.units[1] - units + 1
    assert_whole_objects(tmp_path / "cache")


@pytest.mark.slow
def test_the_regressor_compiles_at_its_ceiling(tmp_path, monkeypatch):
    """The regressor's unit (GROUP_CEILINGS) and cffi's wrapper (WRAPPER_CEILING) are compiled at
    -O1 in a build at -O1, -O2 or -O3, so the higher levels take their objects from the cache and
    compile the other units anew."""
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(tmp_path / "cache"))
    compiled, units = build(RRP, Options(regressor=True, optimize=1)).units
    assert compiled == units
    for level in (2, 3):
        assert build(RRP, Options(regressor=True, optimize=level)).units == (units - 2, units)


@pytest.mark.slow
def test_a_damaged_object_is_compiled_again(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(cache))
    build(RRP)
    (victim,) = [p for p in (cache / "objects").rglob("*.o")][:1]
    victim.write_bytes(victim.read_bytes()[:100])
    result = build(RRP, force=True)
    assert result.units[0] == 1
    assert_whole_objects(cache)
    check = "import sys, rrpgen; print(rrpgen.build(sys.argv[1]).M([0.1, 0.2, 0.3])[0, 0])"
    done = subprocess.run([sys.executable, "-c", check, str(RRP)], capture_output=True, text=True,
                          env=dict(os.environ, RRPGEN_CACHE_DIR=str(cache)))
    assert done.returncode == 0 and float(done.stdout) > 0, done.stderr


@pytest.mark.slow
def test_an_object_cache_that_cannot_be_written_still_builds(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "objects").write_text("not a folder")
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(cache))
    result = build(RRP)
    assert result.units[0] == result.units[1] and not result.cache_notes
    assert build(RRP).cached
