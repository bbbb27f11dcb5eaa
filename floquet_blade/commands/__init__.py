"""Sub-commands of ``floquet-blade`` (one module each, see :mod:`floquet_blade.cli`)."""
