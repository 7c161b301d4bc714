from pathlib import Path

import numpy as np
import pytest

from demcal.core.errors import DumpError
from demcal.measure.dump import parse_dump, read_dump, read_final_snapshot

SNAPSHOT = """ITEM: TIMESTEP
{step}
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-0.26 0.26
-0.02 0.06
-0.12 0.42
ITEM: ATOMS id type x y z vx radius{eol}
1 1 -0.04 0.0051 0.0049989 5.68222e-45 0.005{eol}
2 1 0.02 0.035 0.0149 1e-68 0.005{eol}
""".replace("{eol}", " ")  # LIGGGHTS ends these lines with a space


def test_reads_liggghts_dump_with_trailing_spaces_and_tiny_values():
    (snap,) = parse_dump(SNAPSHOT.format(step=100))
    assert snap.timestep == 100
    assert list(snap.atoms.columns) == ["id", "type", "x", "y", "z", "vx", "radius"]
    np.testing.assert_allclose(snap.column("x"), [-0.04, 0.02])
    assert snap.column("vx")[1] == pytest.approx(1e-68, rel=1e-6)
    np.testing.assert_allclose(snap.box[0], [-0.26, 0.26])


def test_many_snapshots_and_the_final_one(tmp_path: Path):
    path = tmp_path / "d.dump"
    path.write_text(SNAPSHOT.format(step=1) + SNAPSHOT.format(step=2) + SNAPSHOT.format(step=3))
    assert [s.timestep for s in read_dump(path)] == [1, 2, 3]
    assert read_final_snapshot(path).timestep == 3


def test_missing_column_is_named():
    (snap,) = parse_dump(SNAPSHOT.format(step=1))
    with pytest.raises(DumpError, match="no column 'mol'"):
        snap.column("mol")


@pytest.mark.parametrize(
    ("text", "hint"),
    [
        (SNAPSHOT.format(step=1).rsplit("\n", 2)[0], "truncated"),
        (SNAPSHOT.format(step=1).replace("0.0149", "abc"), "unreadable|missing"),
        (
            SNAPSHOT.format(step=1).replace("1 1 -0.04 0.0051 0.0049989 5.68222e-45 0.005 ", "1 1"),
            "missing",
        ),
        ("hello world\n", "expected 'ITEM: TIMESTEP'"),
        ("", "no snapshot"),
        (SNAPSHOT.format(step="x"), "malformed"),
    ],
)
def test_garbage_is_a_dump_error(text, hint):
    with pytest.raises(DumpError, match=hint):
        parse_dump(text, "d.dump")


def test_missing_file(tmp_path: Path):
    with pytest.raises(DumpError, match="no such dump file"):
        read_dump(tmp_path / "none.dump")
