"""Bad and hostile input: each gets exit code 2, one line naming the key or file, no writes.

The catalogue is the table of issue 8; `python -m tests.test_hostile_inputs` prints it
(input → message) from a real run of each entry.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from demcal.cli import app

from .conftest import CASES


def _alias_bomb(levels: int = 8) -> str:
    """Each level refers four times to the one before: 4**8 leaves if expanded."""
    lines = ["a: &a [x, x, x, x, x, x, x, x, x]"]
    for i in range(levels):
        this, before = chr(98 + i), chr(97 + i)
        lines.append(f"{this}: &{this} [" + ", ".join([f"*{before}"] * 4) + "]")
    return "\n".join(lines) + "\n"


BILLION_LAUGHS = _alias_bomb()

# (name, case file text or None for the smoke case, extra args, what the one line must say)
CATALOGUE: list[tuple[str, str | None, list[str], str]] = [
    ("yaml syntax error", "particles: {count: 3\n", [], "not valid YAML"),
    ("tab indentation", "particles:\n\tcount: 3\n", [], "not valid YAML"),
    ("non-mapping document", "- 1\n- 2\n", [], "must be a mapping"),
    ("scalar document", "just words\n", [], "must be a mapping"),
    ("duplicate keys", "particles: {count: 3}\nparticles: {count: 4}\n", [], "duplicate key"),
    ("unknown top key", "partcles: {count: 3}\n", [], "partcles: unknown key"),
    ("unknown nested key", "particles: {radius: 0.005}\n", [], "particles.radius: unknown key"),
    ("description is no key", "description: shell rm -rf /\n", [], "description: unknown key"),
    ("wrong type: string for number", "particles: {count: many}\n", [], "particles.count"),
    ("wrong type: number as string", "particles: {diameter_m: '0.01'}\n", [], "diameter_m"),
    ("wrong type: bool for int", "particles: {count: true}\n", [], "particles.count"),
    ("section as scalar", "material: 3\n", [], "material: must be a section"),
    ("NaN", "particles: {diameter_m: .nan}\n", [], "finite number"),
    ("infinity", "run: {max_time_s: .inf}\n", [], "run.max_time_s"),
    ("negative size", "particles: {diameter_m: -0.01}\n", [], "particles.diameter_m"),
    ("zero count", "particles: {count: 0}\n", [], "particles.count"),
    ("zero density", "particles: {density_kg_m3: 0}\n", [], "density_kg_m3"),
    ("poisson too high", "material: {elastic: {poisson_ratio: 0.5}}\n", [], "poisson_ratio"),
    ("poisson negative", "wall: {poisson_ratio: -0.1}\n", [], "wall.poisson_ratio"),
    ("restitution zero", "material: {restitution: {pp: 0}}\n", [], "restitution.pp"),
    ("restitution above 1", "material: {restitution: {pw: 1.5}}\n", [], "restitution.pw"),
    ("negative friction", "material: {static_friction: {pp: -0.2}}\n", [], "static_friction.pp"),
    (
        "negative rolling friction",
        "material: {rolling_friction: {convention: length_m, pp: -1e-5, pw: 0}}\n",
        [],
        "rolling_friction.pp",
    ),
    (
        "rolling friction without convention",
        "material: {rolling_friction: {pp: 5e-5, pw: 1e-4}}\n",
        [],
        "convention",
    ),
    ("time step of 1 Rayleigh time", "run: {time_step_fraction: 1.0}\n", [], "Rayleigh"),
    ("time step zero", "run: {time_step_fraction: 0}\n", [], "time_step_fraction"),
    ("bed larger than the box", "particles: {count: 6000}\n", [], "particles.count"),
    ("plate wider than the box", "geometry: {plate_width_d: 45}\n", [], "plate_width_d"),
    ("bed above the box", "geometry: {bed_height_d: 50}\n", [], "bed_height_d"),
    (
        "both shear and Young's modulus",
        "material: {elastic: {shear_modulus_pa: 8e7, youngs_modulus_pa: 2e8}}\n",
        [],
        "not both",
    ),
    ("Young's modulus below the SI floor", "wall: {youngs_modulus_pa: 1.0e6}\n", [], "5e+06"),
    ("run shorter than its stages", "run: {max_time_s: 2.0}\n", [], "max_time_s"),
    ("reversed band", "measure: {band: [0.9, 0.1]}\n", [], "low < high"),
    ("unknown reading", "measure: {method: eyeball}\n", [], "measure.method"),
    (
        "enormous particle count",
        "particles: {count: 50000000}\ngeometry: {bed_height_d: 1000, box_height_d: 1000}\n",
        [],
        "CPU-hours",
    ),
    ("python object tag", "particles: !!python/object/apply:os.system ['id']\n", [], "YAML"),
    ("unknown tag", "particles: !include other.yaml\n", [], "YAML"),
    ("deep nesting", "a: " + "[" * 5000 + "]" * 5000 + "\n", [], "YAML"),
    ("alias bomb", BILLION_LAUGHS, [], "unknown key"),
    ("newline in name", 'name: "a\\nshell touch /tmp/x"\n', [], "name"),
    ("LIGGGHTS command in name", "name: shell touch x\n", [], "name"),
    ("include in name", "name: 'include /etc/passwd'\n", [], "name"),
    ("variable in name", "name: ${x}\n", [], "name"),
    ("path separator in name", "name: ../../etc/cron.d/x\n", [], "name"),
    ("dot-dot name", "name: ..\n", [], "name"),
    (
        "command in a choice",
        "material: {rolling_friction: {convention: 'shell ls', pp: 0, pw: 0}}\n",
        [],
        "convention",
    ),
    ("--set without =", None, ["--set", "material.static_friction.pp"], "key.path=value"),
    ("--set bad path", None, ["--set", "material..pp=0.4"], "dot-separated"),
    ("--set path with slash", None, ["--set", "../x=1"], "dot-separated"),
    ("--set unknown key", None, ["--set", "material.static_friction.xx=1"], "unknown key"),
    ("--set mapping value", None, ["--set", "particles={count: 3}"], "not a mapping"),
    ("--set bad value", None, ["--set", "particles.count=[1,"], "not valid YAML"),
    ("--set string for number", None, ["--set", "particles.count=shell"], "particles.count"),
    ("--set into a number", None, ["--set", "particles.count.x=1"], "not a section"),
    ("--seed negative", None, ["--seed", "-3"], "run.seed"),
    ("--np zero", None, ["--np", "0"], "mpi_ranks"),
    ("missing case file", "MISSING", [], "cannot read case file"),
]
MAX_CASE = "a: 1\n" + "b: " + "x" * 1_100_000 + "\n"
CATALOGUE.append(("huge case file", MAX_CASE, [], "at most"))

runner = CliRunner()


def write_entry(tmp_path: Path, text: str | None) -> Path:
    if text is None:
        return CASES / "smoke.yaml"
    case = tmp_path / "case.yaml"
    if text != "MISSING":
        case.write_text(text)
    return case


def run_entry(tmp_path: Path, case: Path, extra: list[str]):
    out = tmp_path / "runs"
    return runner.invoke(app, ["run", str(case), "--out", str(out), *extra]), out


def test_catalogue_has_at_least_30_entries():
    assert len(CATALOGUE) >= 30
    assert len({name for name, *_ in CATALOGUE}) == len(CATALOGUE)


@pytest.mark.parametrize(
    ("name", "text", "extra", "hint"), CATALOGUE, ids=[c[0] for c in CATALOGUE]
)
def test_hostile_input_is_refused_in_one_line(tmp_path: Path, name, text, extra, hint):
    case = write_entry(tmp_path, text)
    before = sorted(p.name for p in tmp_path.iterdir())
    result, out = run_entry(tmp_path, case, extra)
    assert result.exit_code == 2, (name, result.output)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("demcal: error: ")
    assert hint in lines[0], lines[0]
    assert "Traceback" not in result.output
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


if __name__ == "__main__":
    import tempfile
    import time

    started = time.monotonic()
    print("| # | input | message (exit 2) |\n|---|---|---|")
    for number, (name, text, extra, _hint) in enumerate(CATALOGUE, start=1):
        with tempfile.TemporaryDirectory() as tmp:
            result, _ = run_entry(Path(tmp), write_entry(Path(tmp), text), extra)
            message = result.stderr.strip().replace(tmp, "TMP").replace("|", "\\|")
            print(f"| {number} | {name} | `{message[:180]}` (exit {result.exit_code}) |")
    print(f"\n{len(CATALOGUE)} entries in {time.monotonic() - started:.2f} s")
