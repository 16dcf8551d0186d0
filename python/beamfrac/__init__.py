"""beamfrac: brittle fracture of a disordered 3D beam lattice and the roughness of its crack.

The package runs the same Rust code as the ``beamfrac`` command line (it is built from the
same crates, by maturin), so a run here gives the events, crack surface and widths that
``beamfrac run`` gives for the same inputs, bit for bit, and refuses bad input with the
command line's message (as ``ValueError``; ``OSError`` for files).

- :func:`run` breaks one sample; :func:`load` reads a run directory back; both give a
  :class:`Run`, whose :meth:`Run.save` writes the files ``beamfrac run`` writes.
- :mod:`beamfrac.roughness`: W and the local measures of any height map or profile.
- :mod:`beamfrac.scaling`: W(L), local slopes, ζ over windows, the correction fit.
- :mod:`beamfrac.campaign`: run a campaign file's samples, and read a results directory as
  arrays.

Quick start::

    import beamfrac
    r = beamfrac.run(8, 2.0, 1)      # L = 8, D = 2, seed 1
    print(r.w, r.heights.shape)      # the crack's roughness W, the (8, 8) height map

The model (the paper: Skjetne, Helle & Hansen 2014) and every convention are in the
repository's ``docs/model.md``.
"""

from . import campaign, roughness, scaling
from ._beamfrac import __version__
from ._run import Run, load, run

__all__ = ["Run", "run", "load", "roughness", "scaling", "campaign", "__version__"]
