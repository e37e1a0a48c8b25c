"""The assembly as a domain model: :class:`masst.assembly.model.Assembly` (what an
assembly file says, checked, made by :func:`masst.load_assembly`) and its
:meth:`~masst.assembly.model.Assembly.build`, with
:class:`masst.assembly.prepared.PreparedAssembly` for repeated builds. No file I/O here.

The coupling and interconnection it builds with are the primitives of
:mod:`masst.core.couple` and :mod:`masst.core.interconnect`, below the component
models that use them too.
"""
