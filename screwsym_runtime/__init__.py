"""screwsym_runtime: the hand-written runtime of the generated kernels, once in the repository.

Imported by the library ``screwsym`` and by the generated package ``screwsym_kernels``; imports
NumPy (and, in its compiled modules, numba) and never the library. Its modules:

* :mod:`.policy`: the decision policy (tolerances, gates, rules; ``screwsym.policy`` is this module);
* :mod:`.runtime`: errors, input checks, result types, the policy's per-row routes (NumPy);
* :mod:`.ndof`: the n-DOF ω-basis route (NumPy), on the derived eigen-solvers;
* :mod:`.compiled`: the numba settings, the keyed on-disk cache and the Python side of a
  compiled call (imported only with ``backend="numba"``);
* :mod:`.omega_ndof_numba`, :mod:`.ndof_numba`: the compiled n-DOF ω-basis (drivers, head; the
  stages after M's eigen-solve), in lanes.

The modules that run the derived closed forms (:mod:`.ndof`, :mod:`.omega_ndof_numba`) take them from
``screwsym_kernels`` (``_eigen``, ``_blocks_*``), imported where they are used, never when
this package is imported. See ``docs/kernels.md``.
"""
