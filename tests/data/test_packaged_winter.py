"""The Winter (2009) tables shipped inside the package: complete, intact, and the project's."""

from __future__ import annotations

import hashlib
from pathlib import Path

from sagittal.reference.gait import PACKAGED_WINTER_DIR

#: The project's copy of the data, beside the checkout, where there is one.
SHARED = Path(__file__).resolve().parents[3] / "shared" / "data" / "winter2009"


def _manifest() -> dict[str, str]:
    rows = (PACKAGED_WINTER_DIR / "SHA256SUMS").read_text(encoding="utf-8").splitlines()
    return {name: digest for digest, name in (row.split("  ", 1) for row in rows if row.strip())}


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_every_packaged_file_matches_its_recorded_hash() -> None:
    manifest = _manifest()
    assert "PROVENANCE.md" in manifest and "winter2009_A5_grf_cop.csv" in manifest
    on_disk = {p.name for p in PACKAGED_WINTER_DIR.iterdir()} - {"SHA256SUMS", "README.md"}
    assert on_disk == set(manifest)
    for name, digest in manifest.items():
        assert _sha256(PACKAGED_WINTER_DIR / name) == digest, name


def test_packaged_copy_equals_the_projects_data_where_it_exists() -> None:
    """Where ``../shared/data/winter2009`` exists, the packaged copy is that folder, byte for byte;
    without it (a user's clone), the recorded hashes are what that folder held when copied."""
    if not SHARED.is_dir():
        assert set(_manifest()) >= {"PROVENANCE.md", "winter2009_A4_joint_angles.csv"}
        return
    shared = {p.name: _sha256(p) for p in SHARED.iterdir() if p.is_file()}
    assert shared == _manifest()


def test_the_citation_ships_with_the_data() -> None:
    readme = (PACKAGED_WINTER_DIR / "README.md").read_text(encoding="utf-8")
    assert "Winter DA (2009)" in readme and "PROVENANCE.md" in readme
