"""Sub-commands of the ``booby-inspection`` CLI (see booby_inspection.cli)."""
