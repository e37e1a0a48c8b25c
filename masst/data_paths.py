"""Where the shipped component data and assembly files live, and the shipped assembly names.

In the repository they are kept at the top (``components/``, ``assemblies/``),
beside the code, where engineers read and edit them. The wheel ships them
inside the package as ``masst/components`` and ``masst/assemblies`` (read
with :mod:`importlib.resources`); a source tree (an editable install, or the
repository on ``PYTHONPATH``) has no such folders and uses the top-level ones.

Shipped assemblies are named by their file name without ``.yaml``
(``"seed001_heave_coning"``), and ``"reference"`` names the reference
helicopter (``reference_helicopter.yaml``).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .errors import MasstError

__all__ = ["repo_root", "components_dir", "assemblies_dir", "shipped_assemblies",
           "assembly_path", "REFERENCE", "REFERENCE_AIRFRAME_TABLE"]

#: The short name of the reference helicopter's assembly.
REFERENCE = "reference"

#: The reference airframe's modal table, inside :func:`components_dir` (built by
#: ``components/airframe/build_reference_airframe.py``).
REFERENCE_AIRFRAME_TABLE = "airframe/reference_airframe.npz"


def repo_root() -> Path:
    """The folder above the package (the repository, in a source tree)."""
    return Path(__file__).resolve().parents[1]


def _folder(name: str) -> Path:
    inside = resources.files(__package__).joinpath(name)
    if inside.is_dir():  # installed from the wheel
        return Path(str(inside))
    top = repo_root() / name  # a source tree
    if top.is_dir():
        return top
    raise MasstError(f"shipped data folder {name!r} not found: neither {str(inside)!r} (an "
                     f"installed wheel) nor {str(top)!r} (a source tree) exists; reinstall "
                     f"MASST-py")


def components_dir() -> Path:
    """The shipped component data (``components/``).

    >>> components_dir().name
    'components'
    """
    return _folder("components")


def assemblies_dir() -> Path:
    """The shipped assembly files (``assemblies/``).

    >>> (assemblies_dir() / "minimal.yaml").exists()
    True
    """
    return _folder("assemblies")


def shipped_assemblies() -> dict[str, Path]:
    """Shipped assembly name -> file (``"reference"`` included).

    >>> names = shipped_assemblies()
    >>> names["reference"].name, "seed001_heave_coning" in names
    ('reference_helicopter.yaml', True)
    """
    files = {p.stem: p for p in sorted(assemblies_dir().glob("*.yaml"))}
    if "reference_helicopter" in files:
        files = {REFERENCE: files["reference_helicopter"], **files}
    return files


def assembly_path(value) -> Path:
    """The file of an assembly given as a path or a shipped name.

    An existing file wins; otherwise a bare name (no folder, no suffix) that
    is one of :func:`shipped_assemblies` gives its file; anything else is
    returned as a path (the loader then reports the missing file).

    Examples
    --------
    >>> assembly_path("reference").name
    'reference_helicopter.yaml'
    """
    path = Path(value)
    if path.exists() or path.suffix or len(path.parts) != 1:
        return path
    return shipped_assemblies().get(str(value), path)
