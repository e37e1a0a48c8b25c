"""What a component type is: a builder and the options it takes, with their units.

Each :class:`ComponentType` points at a builder function (imported only when
used) and declares every option it accepts with the unit the builder expects,
so that a YAML value such as ``"330 rpm"`` is converted to what the builder
wants (``omega_rpm`` wants rpm, ``k_s`` wants N/m) and a misspelt option is
reported with the closest valid name before anything is built.

Components do not read files. A type whose builder needs a file's content says so:
an option with ``reads`` names a file of that kind, and ``shipped`` names files of
the shipped component data; the assembly layer reads them (with :mod:`masst.io`)
and the builder receives what was read.

The table of the built-in types is :mod:`masst.parts.component_types`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

__all__ = ["OptionSpec", "ComponentType"]


@dataclass(frozen=True)
class OptionSpec:
    """One option of a component type.

    Attributes
    ----------
    kwarg : str
        Keyword argument of the builder receiving the value.
    unit : str
        Unit the builder expects (pint expression); ``""`` for dimensionless
        numbers, ``None`` for non-numeric values (names, lists, flags).
    description : str
        One line for ``masst components``.
    reads : str, optional
        The option names a file of this kind (``"modal_table"``): the builder's
        keyword receives the file's content, read by the assembly layer, not the path.
        Such an option is required.
    """

    kwarg: str
    unit: str | None = ""
    description: str = ""
    reads: str | None = None


@dataclass(frozen=True)
class ComponentType:
    """A buildable component type.

    Attributes
    ----------
    name : str
        The name an assembly file gives as ``type:``.
    target : str
        ``"module:function"`` of the builder.
    description : str
        One line for ``masst components``.
    options : mapping of str to OptionSpec
        The options an assembly file may give.
    shipped : mapping of str to (str, str)
        Builder keyword -> (file kind, path inside the shipped ``components/`` folder):
        shipped data the builder receives on every build, read by the assembly layer.
    """

    name: str
    target: str
    description: str
    options: Mapping[str, OptionSpec] = field(default_factory=dict)
    shipped: Mapping[str, tuple[str, str]] = field(default_factory=dict)

    def builder(self) -> Callable:
        """Import and return the builder function."""
        module, _, func = self.target.partition(":")
        return getattr(importlib.import_module(module), func)
